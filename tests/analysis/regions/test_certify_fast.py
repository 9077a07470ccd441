"""The fast certified tier: the same levels, the same proofs, never a looser enclosure.

``enclosure_reference.npz`` holds boxes and the output enclosures the earlier
enclosure (one partition of the whole output universe for every box) computed
on them, for the default system, a product-implication variant of it and two
corpus systems (tests/corpus/README.md names their sources).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import (
    COUNTEREXAMPLE,
    PROVEN,
    UNREFINED,
    Covered,
    certify,
    implied_levels,
)
from fuzzytrack.analysis.regions.enclosure import enclose_fis
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.analysis.regions.levels import (
    Levels,
    covered_components,
    default_domain,
    level_gap,
)
from fuzzytrack.analysis.regions.tiers import certified_region
from fuzzytrack.controller.config import default_config, load_fis_config

HERE = Path(__file__).parent
CORPUS = HERE.parents[1] / "corpus"
REFERENCE = np.load(HERE / "enclosure_reference.npz")
FIS = default_config().fis
SYSTEMS = {
    "default": FIS,
    "default_prod": dataclasses.replace(FIS, imp_method="prod", and_method="prod"),
    "wentaobi_ts": load_fis_config(CORPUS / "wentaobi_ts.fis").fis,
    "auvsl_controller": load_fis_config(CORPUS / "auvsl_controller.fis").fis,
}
CONFIG = default_config()
#: The default's lambda and level window in ``find_region(default_config(),
#: RegionSettings.full())``, and the levels its branch and bound certified before
#: the fast path (same boxes, every box refined).
LAM, WINDOW = 0.3556558820077846, (0.1353515511489583, 0.26014174645028965)
LEVELS = (0.17539643289059578, 0.19173810269025562)


@pytest.mark.parametrize("name", SYSTEMS)
def test_the_enclosure_is_never_looser_than_before_and_contains_the_engine(name) -> None:
    fis = SYSTEMS[name]
    lo, hi = REFERENCE[f"{name}_lo"], REFERENCE[f"{name}_hi"]
    enc = enclose_fis(fis, lo, hi)
    old_lo, old_hi = REFERENCE[f"{name}_out_lo"], REFERENCE[f"{name}_out_hi"]
    assert (enc.output.lo >= old_lo).all() and (enc.output.hi <= old_hi).all()
    assert (enc.always_fires | ~REFERENCE[f"{name}_fires"]).all()
    rng = np.random.default_rng(7)
    u = rng.uniform(0.0, 1.0, (lo.shape[0], 40, lo.shape[1]))
    points = lo[:, None, :] + u * (hi - lo)[:, None, :]
    out = fis.evaluate(points.reshape(-1, lo.shape[1]))[:, 0].reshape(lo.shape[0], 40)
    ok = np.isfinite(out)
    assert ok[enc.always_fires].all()
    low = np.broadcast_to(enc.output.lo[:, None], out.shape)
    high = np.broadcast_to(enc.output.hi[:, None], out.shape)
    assert ((low[ok] <= out[ok]) & (out[ok] <= high[ok])).all()
    # not vacuous: the small boxes of the default are tight
    if name == "default":
        small = ((hi - lo) < np.array([0.03, 0.4])).all(axis=1) & enc.always_fires
        assert small.sum() > 10 and np.median((enc.output.hi - enc.output.lo)[small]) < 1.0


def _leaves(cert) -> dict:
    b = cert.boxes
    keys = zip(b.d.lo.tolist(), b.d.hi.tolist(), b.phi.lo.tolist(), b.phi.hi.tolist(), strict=True)
    return dict(zip(keys, cert.status.tolist(), strict=True))


def enclosed(cert) -> set:
    """The boxes whose derivative was enclosed (the others have ``[-inf, inf]``)."""
    b, keep = cert.boxes, np.isfinite(cert.vdot.hi)
    return set(
        zip(b.d.lo[keep].tolist(), b.d.hi[keep].tolist(), b.phi.lo[keep].tolist(),
            b.phi.hi[keep].tolist(), strict=True)
    )  # fmt: skip


def _compare(controller, candidate, domain, **options) -> None:
    """The levels-only run: same levels, same statuses on the boxes both runs keep."""
    fast = certify(controller, candidate, domain, levels_only=True, **options)
    full = certify(controller, candidate, domain, **options)
    assert fast.levels == full.levels
    assert fast.stats["boxes_evaluated"] < full.stats["boxes_evaluated"]
    a, b = _leaves(fast), _leaves(full)
    common = a.keys() & b.keys()
    assert len(common) > 0.3 * len(a)
    # the same proofs on the boxes both enclosed (the fast run skips some it keeps whole)
    assert all(b[k] == PROVEN for k in common if a[k] == PROVEN)
    assert all(a[k] == PROVEN for k in common & enclosed(fast) if b[k] == PROVEN)
    # a box the fast run did not refine is never claimed proven by it
    only = a.keys() - b.keys()
    assert all(a[k] in (UNREFINED, COUNTEREXAMPLE) for k in only)
    tiles = sum((k[1] - k[0]) * (k[3] - k[2]) for k in a)
    assert tiles == pytest.approx(sum((k[1] - k[0]) * (k[3] - k[2]) for k in b), rel=1e-12)


def test_levels_only_gives_the_default_the_same_levels_and_proofs() -> None:
    ctl = CONFIG.controller
    cand = Candidate("corrected", LAM, CONFIG.params)
    _compare(ctl, cand, default_domain(ctl), refine_levels=WINDOW, min_width=(1 / 64, 1 / 64))


def test_levels_only_gives_a_corpus_system_the_same_levels_and_proofs() -> None:
    config = load_fis_config(CORPUS / "wentaobi_ts.fis")
    ctl = config.controller
    cand = Candidate("corrected", 1.0, config.params)
    _compare(ctl, cand, default_domain(ctl), min_width=(1 / 16, 1 / 16))


def test_the_default_certified_levels_are_those_of_the_full_refinement() -> None:
    ctl = CONFIG.controller
    cand = Candidate("corrected", LAM, CONFIG.params)
    hint = Levels(WINDOW[0] / 0.8, WINDOW[1] / 1.25, 0.0, math.inf)
    result, cert = certified_region(ctl, cand, default_domain(ctl), hint=hint)
    assert result.is_proof
    assert cert.stats["refine_levels"] == pytest.approx(list(WINDOW), rel=1e-12)
    assert (result.levels.ultimate_bound, result.levels.roa_level) == pytest.approx(
        LEVELS, rel=1e-12
    )
    # every box that fixes the levels is decided by a sound proof or a real counterexample
    bad = cert.status != PROVEN
    gap = (
        bad
        & (cert.value.lo < result.levels.roa_level)
        & (cert.value.hi > result.levels.ultimate_bound)
    )
    assert not gap.any()
    assert (cert.vdot.hi[cert.status == PROVEN] < 0.0).all()


def test_implied_boxes_cannot_change_the_levels() -> None:
    # covered: [0, 0.1] (floor), [0.1, 0.3], a box at [0.5, 0.6] above every open level
    covered = Covered(np.array([0.1, 0.5]), np.array([0.3, 0.6]), np.empty(0), np.empty(0))
    value = Interval(np.array([0.15, 0.25, 0.55, 0.7, 0.2]), np.array([0.2, 0.4, 0.58, 0.8, 0.3]))
    open_ = np.array([True, True, True, True, False])
    implied = implied_levels(covered, value, open_, 0.1, 1.0)
    # inside the covered run; straddles its top; inside [0.5, 0.6]; above c* <= 0.5; not open
    assert implied.tolist() == [True, False, True, True, False]
    # whatever the open boxes turn out, the levels are those without the implied ones
    for proven in np.ndindex(2, 2, 2, 2):
        keep = [i for i in range(4) if not proven[i]]
        lo = np.concatenate([covered.lo, value.lo[keep]])
        hi = np.concatenate([covered.hi, value.hi[keep]])
        without = [i for i in keep if not implied[i]]
        lo2 = np.concatenate([covered.lo, value.lo[without]])
        hi2 = np.concatenate([covered.hi, value.hi[without]])
        assert level_gap(lo, hi, 0.1, 1.0) == level_gap(lo2, hi2, 0.1, 1.0)
    # a witness above the open run bounds c* as a covered box does
    witness = Covered(np.array([0.1]), np.array([0.3]), np.array([0.45]), np.array([0.45]))
    assert implied_levels(witness, value, open_, 0.1, 1.0)[3]
    assert not implied_levels(witness, value, open_, 0.1, math.inf)[1]


def test_covered_components_merge_touching_intervals() -> None:
    starts, ends = covered_components([0.2, 0.05, 0.5, 0.6], [0.3, 0.2, 0.6, 0.7], 0.1)
    assert starts.tolist() == [0.0, 0.5] and ends.tolist() == [0.3, 0.7]
