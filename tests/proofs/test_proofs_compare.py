"""Tests of fuzzytrack.proofs.compare: the decision procedure behind every verdict."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import sympy as sp
from fuzzytrack.proofs import compare as C
from fuzzytrack.proofs.symbols import d, phi, theta, x, y


def test_identity_is_symbolic():
    c = C.compare(sp.sin(phi + theta), sp.sin(phi) * sp.cos(theta) + sp.cos(phi) * sp.sin(theta))
    assert c.equal is True and c.method == "symbolic" and c.witness is None


def test_difference_gives_a_true_counterexample():
    a, b = sp.cos(phi) / d, sp.cos(phi) / d + sp.sin(phi) ** 2 / 1000
    c = C.compare(a, b)
    assert c.equal is False and c.witness is not None
    # the witness really separates the two sides, in ordinary floating point
    f = sp.lambdify((d, phi), a - b)
    assert abs(f(float(c.witness[d]), float(c.witness[phi]))) > 1e-9


def test_rows_are_compared_one_by_one():
    assert C.compare(sp.Matrix([x, y]), sp.Matrix([x, y])).equal is True
    c = C.compare((x, y), (x, y + x**2))
    assert c.equal is False and c.difference[0] == 0 and c.difference[1] != 0


def test_numeric_fallback_is_reported(monkeypatch):
    # make the symbolic rewrites powerless: agreement can then only be numeric
    monkeypatch.setattr(C, "_cheap", lambda e: e)
    monkeypatch.setattr(C, "_thorough", lambda e: e)
    c = C.compare(sp.cos(phi) ** 2, 1 - sp.sin(phi) ** 2)
    assert c.equal is True and c.method == "numeric" and c.n_points > 0
    assert "only numerically" in c.describe()


def test_tiny_differences_are_undecided():
    c = C.compare(x, x + sp.Float("1e-30", 60) * sp.sin(x) ** 2)
    assert c.equal is None


def test_samples_respect_the_domain_and_the_seed():
    rng = np.random.default_rng(1)
    domain = {d: (Fraction(1, 10), Fraction(10))}
    points = [C.sample({d, phi}, rng, domain) for _ in range(200)]
    assert all(Fraction(1, 10) < p[d] < 10 for p in points)
    assert all(-2 < p[phi] < 2 for p in points)
    again = [C.sample({d, phi}, np.random.default_rng(1), domain)]
    assert again[0] == points[0]


def test_exact_evaluation_and_formatting():
    assert C.at(sp.sin(phi) / d, {phi: sp.pi / 6, d: 2}) == sp.Rational(1, 4)
    assert C.format_point({phi: sp.pi / 6, d: 2}) == "d = 2, phi = pi/6"
