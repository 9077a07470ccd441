"""Tests of fuzzytrack.proofs.printed: the transcription keeps the paper's numbers, signs and
typos.

The expected coefficients below are read off the paper's text (section 2-3), not off
this package: they are the independent reason for each assertion.
"""

from __future__ import annotations

import sympy as sp
from fuzzytrack.proofs import printed as P
from fuzzytrack.proofs.symbols import (
    Omega,
    Omega_F,
    Omega_L,
    Omega_T,
    V,
    beta,
    d,
    ddot,
    ell,
    k,
    lam,
    nu,
    nu_R,
    nu_T,
    nuhat_T,
    phi,
    phidot,
    r_w,
    theta,
)


def _coeff(expr: sp.Expr, term: sp.Expr) -> sp.Expr:
    """The coefficient of ``term`` in the expanded ``expr``."""
    return sp.expand(expr).coeff(term)


def test_twenty_numbered_equations_in_order():
    assert [e.key for e in P.EQUATIONS] == [f"({i})" for i in range(1, 21)]
    assert all(e.rows and e.source and e.where for e in P.EQUATIONS)


def test_equation_2_keeps_the_printed_sign():
    # (2): Omega = r_w/l (Omega_L - Omega_R)
    assert sp.diff(P.EQ2.rows[0].rhs, Omega_L) == r_w / ell


def test_error_dynamics_signs_as_printed():
    # (12) and (16) use an undefined nu; (14), (15), (18) use nu_R; (16) has +nu/d sin(phi)
    # and -Omega; (18) has +Omega and -nu_R/d sin(phi)
    (r12,), (r16,) = P.EQ12.rhs(), P.EQ16.rhs()
    assert nu in r12.free_symbols and nu in r16.free_symbols
    assert sp.diff(r16, Omega) == -1 and _coeff(r16, sp.sin(phi)) == nu / d
    for eq in (P.EQ14, P.EQ15):
        assert sp.diff(eq.rows[0].rhs, Omega) == -1
        assert nu_R in eq.rows[0].rhs.free_symbols
    ddot18, phidot18 = P.EQ18.rhs()
    assert _coeff(ddot18, sp.cos(phi)) == -nu_R and sp.diff(ddot18, nuhat_T) == 1
    assert sp.diff(phidot18, Omega) == 1
    assert _coeff(phidot18, sp.sin(phi)) == -nu_R / d
    assert sp.diff(phidot18, Omega_T) == 1
    assert P.EQ18.rows[1].lhs == phidot and P.EQ18.rows[0].lhs == ddot


def test_control_law_and_proof_as_printed():
    assert P.EQ19.rows[0].lhs == Omega_F and P.EQ19.rows[0].rhs == -k * phi
    vdot = P.PROOF_VDOT.rows[0].rhs
    assert _coeff(vdot, sp.sin(phi)) == nu_R / d * phi
    assert _coeff(vdot, sp.cos(phi)) == -lam * nu_R
    assert sp.diff(vdot, k) == -(phi**2)
    bound = P.PROOF_BOUND.rows[0].rhs
    assert bound.subs(phi, 0) == -lam * (nu_R - nu_T)
    assert P.PROOF_INEQ_COS.rows[0].rel == ">=" and P.PROOF_INEQ_SIN.rows[0].rel == "<="
    assert P.PROOF_CANDIDATE.rows[0].rhs == phi**2 / 2 + lam * d


def test_relations_as_printed():
    row = P.REL_GEOMETRY.rows[0]
    assert sp.expand(row.lhs - row.rhs) == theta + phi - beta - sp.pi
    assert P.REL_DELTA_DOT.rows[0].rhs.free_symbols >= {nu_R, nu_T}
    assert V not in P.REL_DELTA_DOT.rows[0].rhs.free_symbols


def test_atan2_transcription_has_six_cases():
    assert len(P.ATAN2_PIECEWISE.args) == 6
    assert P.ATAN2_PIECEWISE.args[-1].expr is sp.nan


def test_display_forms():
    assert P.EQ12.latex().startswith(r"\dot{d} = ")
    assert r"\varphi" in P.EQ16.latex() and r"\operatorname{atan2}" in P.EQ11.latex()
    assert P.EQ4.latex().startswith(r"\begin{aligned}") and "&=" in P.EQ4.latex()
    assert P.EQ5.text().count("\n") == 0 and "[xdot; ydot; thetadot]" in P.EQ5.text()
    assert P.REL_PHI_RANGE.text() == "phi in (-pi, pi]"
    assert P.REL_15_TO_16.text() == P.REL_15_TO_16.source  # a claim made in words
    both = P.Shown("a", "b") + P.Shown("c", "d")
    assert (both.latex, both.text) == ("ac", "bd")
