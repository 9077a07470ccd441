"""Tests of fuzzytrack.controller.defuzz: the closed-form and the sampled defuzzifiers.

The exact defuzzifiers are given hand-built piecewise-linear aggregates whose
centroid, bisector and maxima are computed by hand here; the sampled ones are
checked against their definitions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.controller import defuzz
from fuzzytrack.controller.defuzz import Segments
from hypothesis import given, settings
from hypothesis import strategies as st


def segments(xs: list[float], ys: list[float]) -> Segments:
    """One row: the polyline through (xs, ys), as midpoint/width/value/slope segments."""
    x0, x1 = np.array(xs[:-1]), np.array(xs[1:])
    y0, y1 = np.array(ys[:-1]), np.array(ys[1:])
    w = x1 - x0
    s = np.where(w > 0, (y1 - y0) / np.where(w > 0, w, 1.0), 0.0)
    return Segments(xm=((x0 + x1) / 2)[None], w=w[None], fm=((y0 + y1) / 2)[None], s=s[None])


def stack(*rows: Segments) -> Segments:
    return Segments(
        *(np.concatenate([getattr(r, f) for r in rows]) for f in ("xm", "w", "fm", "s"))
    )


# The triangle trimf(0, 1, 3) cut at 0.5: rises 0 -> 0.5 on [0, 0.5], flat to 2, falls to 0 at 3.
CLIPPED = segments([0.0, 0.5, 2.0, 3.0], [0.0, 0.5, 0.5, 0.0])
# Pieces: triangle area 1/8 centroid 1/3; rectangle 3/4 at 5/4; triangle 1/4 at 7/3.
CLIPPED_AREA = 1 / 8 + 3 / 4 + 1 / 4
CLIPPED_CENTROID = (1 / 8 * 1 / 3 + 3 / 4 * 5 / 4 + 1 / 4 * 7 / 3) / CLIPPED_AREA  # = 25/18
# Half the area (9/16): 1/8 from the first piece, the remaining 7/16 at height 1/2 -> 7/8.
CLIPPED_BISECTOR = 0.5 + (9 / 16 - 1 / 8) / 0.5  # = 11/8


def test_hand_values_are_what_the_comments_say() -> None:
    assert CLIPPED_CENTROID == pytest.approx(25 / 18, abs=1e-15)
    assert CLIPPED_BISECTOR == pytest.approx(11 / 8, abs=1e-15)


def test_exact_on_a_clipped_triangle() -> None:
    value, area = defuzz.centroid_exact(CLIPPED)
    assert area[0] == pytest.approx(CLIPPED_AREA, abs=1e-15)
    assert value[0] == pytest.approx(25 / 18, abs=1e-15)
    assert defuzz.bisector_exact(CLIPPED)[0][0] == pytest.approx(11 / 8, abs=1e-15)
    assert defuzz.som_exact(CLIPPED)[0][0] == pytest.approx(0.5, abs=1e-15)
    assert defuzz.lom_exact(CLIPPED)[0][0] == pytest.approx(2.0, abs=1e-15)
    assert defuzz.mom_exact(CLIPPED)[0][0] == pytest.approx(1.25, abs=1e-15)


def test_exact_on_a_scaled_triangle() -> None:
    """trimf(0, 1, 3) scaled by 1/2 (prod): centroid (0 + 1 + 3) / 3, bisector 3 - sqrt(3)."""
    tri = segments([0.0, 1.0, 3.0], [0.0, 0.5, 0.0])
    assert defuzz.centroid_exact(tri)[0][0] == pytest.approx(4 / 3, abs=1e-15)
    # Area right of x is (3 - x)^2 / 8; it must be 3/8 (half of 3/4): x = 3 - sqrt(3).
    assert defuzz.bisector_exact(tri)[0][0] == pytest.approx(3 - math.sqrt(3), abs=1e-14)
    for fn in (defuzz.som_exact, defuzz.lom_exact, defuzz.mom_exact):
        assert fn(tri)[0][0] == pytest.approx(1.0, abs=1e-15)


def test_two_equal_peaks() -> None:
    """Disjoint maxima: som is the left one, lom the right one, mom (FuzzyLite) their midpoint."""
    row = segments([0.0, 1.0, 2.0, 4.0, 5.0, 6.0], [0.0, 0.8, 0.0, 0.0, 0.8, 0.0])
    assert defuzz.som_exact(row)[0][0] == 1.0
    assert defuzz.lom_exact(row)[0][0] == 5.0
    assert defuzz.mom_exact(row)[0][0] == 3.0
    assert defuzz.centroid_exact(row)[0][0] == pytest.approx(3.0, abs=1e-15)
    # The bisector of two equal, separated triangles: the left end of the empty gap.
    assert defuzz.bisector_exact(row)[0][0] == pytest.approx(2.0, abs=1e-15)


def test_vertical_flank() -> None:
    """A shoulder (a == b): a zero-width segment carries no area and does not break maxima."""
    row = segments([0.0, 1.0, 1.0, 3.0, 4.0], [0.0, 0.0, 1.0, 1.0, 0.0])
    value, area = defuzz.centroid_exact(row)
    # Rectangle [1, 3] (area 2, centre 2) + triangle [3, 4] (area 1/2, centre 10/3).
    assert area[0] == pytest.approx(2.5, abs=1e-15)
    assert value[0] == pytest.approx((2 * 2 + 0.5 * 10 / 3) / 2.5, abs=1e-15)
    assert defuzz.som_exact(row)[0][0] == 1.0
    assert defuzz.lom_exact(row)[0][0] == 3.0
    assert defuzz.bisector_exact(row)[0][0] == pytest.approx(1 + 1.25, abs=1e-15)


def test_rows_are_independent_and_zero_area_is_reported() -> None:
    empty = segments([0.0, 1.0, 2.0, 3.0], [0.0, 0.0, 0.0, 0.0])
    both = stack(CLIPPED, empty, CLIPPED)
    for d in defuzz.DEFUZZIFIERS.values():
        with np.errstate(all="raise"):
            value, area = d.exact(both)
        assert area.tolist() == pytest.approx([CLIPPED_AREA, 0.0, CLIPPED_AREA])
        assert value[0] == value[2]


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(0.0, 1.0, allow_subnormal=False), min_size=3, max_size=9),
    st.lists(st.floats(0.05, 2.0), min_size=8, max_size=8),
)
def test_mirrored_aggregate_gives_negated_result_bitwise(ys: list[float], ws: list[float]) -> None:
    """Reflecting the aggregate about 0 negates centroid/mom exactly and swaps som/lom.

    The paper's controller relies on this for Omega_F(d, -phi) == -Omega_F(d, phi).
    """
    xs = np.concatenate([[0.0], np.cumsum(ws[: len(ys) - 1])])
    xs = xs - (xs[0] + xs[-1]) / 2  # about the universe centre 0
    if sum(ys) == 0:
        return
    row = segments(list(xs), ys)
    mirror = segments(list(-xs[::-1]), ys[::-1])
    assert defuzz.centroid_exact(mirror)[0][0] == -defuzz.centroid_exact(row)[0][0]
    assert defuzz.mom_exact(mirror)[0][0] == -defuzz.mom_exact(row)[0][0]
    assert defuzz.som_exact(mirror)[0][0] == -defuzz.lom_exact(row)[0][0]


def test_sampled_definitions() -> None:
    x = np.array([0.5, 1.5, 2.5, 3.5, 4.5])
    y = np.array([[0.0, 1.0, 0.5, 1.0, 0.0], [0.2, 0.2, 0.2, 0.2, 0.2], [0.0] * 5])
    c, area = defuzz.centroid_sampled(x, y)
    assert area.tolist() == pytest.approx([2.5, 1.0, 0.0])
    assert c[:2].tolist() == pytest.approx([2.5, 2.5])
    # First sample where the running sum reaches half of the total.
    assert defuzz.bisector_sampled(x, y)[0][:2].tolist() == [2.5, 2.5]
    assert defuzz.som_sampled(x, y)[0][:2].tolist() == [1.5, 0.5]
    assert defuzz.lom_sampled(x, y)[0][:2].tolist() == [3.5, 4.5]
    assert defuzz.mom_sampled(x, y)[0][:2].tolist() == [2.5, 2.5]


def test_sampled_sums_left_to_right() -> None:
    """FuzzyLite adds samples in order; the centroid must use the same sequential sums."""
    rng = np.random.default_rng(3)
    x = np.linspace(0.05, 9.95, 100)
    y = rng.uniform(0, 1, (3, 100))
    c, area = defuzz.centroid_sampled(x, y)
    for row in range(3):
        s_y = s_xy = 0.0
        for xi, yi in zip(x, y[row], strict=True):
            s_y += yi
            s_xy += xi * yi
        assert area[row] == s_y
        assert c[row] == s_xy / s_y


def test_table_of_defuzzifiers() -> None:
    assert tuple(defuzz.DEFUZZIFIERS) == ("centroid", "bisector", "mom", "som", "lom")
