"""The proof of Theorem 1, step by step.

Theorem 1 claims that the fuzzy law (19) applied to (17)-(18) with
``nu_R > nu_T`` gives ``d -> 0`` and ``phi -> 0``.  Its proof uses the candidate
``V_L = phi^2/2 + lambda d``, writes its derivative, bounds it with four
inequalities, picks ``lambda`` and ``k_min`` and concludes with LaSalle's
principle.  Every step is checked here against the correct dynamics of
:mod:`fuzzytrack.proofs.derive`, and every inequality on its stated range
``|phi| < pi/2`` by a symbolic argument (or a counterexample).

The hypotheses are checked too, including the sign of (19) against Table 1.
Table 1 itself lives in :mod:`fuzzytrack.controller.paper`; the functions that need it take
the rows as an argument (``(distance, angle set, steering set)`` labels), so that
the derivation does not depend on the controller package.

Notation: ``V_L`` is the paper's candidate ``V(d, phi)`` (``V`` is the speed);
``(w_r, w_t)`` are the target's radial and tangential velocity, so the paper's
``nuhat_T = w_r`` and ``Omega_T = w_t / d``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

import sympy as sp
from fuzzytrack.proofs import printed as P
from fuzzytrack.proofs.compare import at, compare, format_point
from fuzzytrack.proofs.derive import left_side_phi, polar_rates
from fuzzytrack.proofs.printed import Shown, shown_rows
from fuzzytrack.proofs.symbols import (
    Omega,
    Omega_F,
    Omega_T,
    V,
    Vdot_L,
    b,
    d,
    d_s,
    ddot,
    k,
    k_min,
    lam,
    nu_R,
    nu_T,
    nuhat_T,
    phi,
    phidot,
    to_latex,
    to_text,
    w_r,
    w_t,
)

__all__ = [
    "Finding",
    "bound_printed",
    "conclusion",
    "final_bound_counterexample",
    "hypotheses",
    "kmin_paper",
    "lyapunov_paper",
    "pursuit_sign",
    "rest_point_with_velocity_rule",
    "steps",
    "vdot_from_printed_18_19",
    "vdot_paper_true",
    "vdot_printed",
]

#: Linguistic sides of Table 1's sets: +1 for the robot's left, -1 for its right.
ANGLE_SET_SIDE = {"rb": -1, "r": -1, "rf": -1, "f": 0, "lf": 1, "l": 1, "lb": 1}
STEERING_SET_SIDE = {"vr": -1, "r": -1, "z": 0, "l": 1, "vl": 1}


@dataclass(frozen=True)
class Finding:
    """A checked hypothesis or proof step.

    Attributes
    ----------
    name : str
        What is checked.
    verdict : {"holds", "fails", "convention", "undecided"}
    printed, derived : Shown
        The paper's statement and the computed one.
    note : str
        The reasoning and, for ``fails``, the counterexample (plain text).
    summary : str
        The note in one sentence, for a table: text with its formulas as ``$...$``
        LaTeX.
    label : str
        The name as text with its formulas as ``$...$`` LaTeX (``"$\\nu_R > \\nu_T$"``);
        empty where the name has no formula.
    """

    name: str
    verdict: str
    printed: Shown
    derived: Shown
    note: str
    summary: str
    label: str = ""

    def as_dict(self) -> dict[str, str]:
        """The JSON form: name, label, verdict, printed, derived, note, summary."""
        return {
            "name": self.name,
            "label": self.label,
            "verdict": self.verdict,
            "printed": self.printed.latex,
            "derived": self.derived.latex,
            "note": self.note,
            "summary": self.summary,
        }


def _eq(lhs: sp.Basic, rhs: sp.Basic, rel: str = "=") -> Shown:
    return shown_rows([lhs], [rhs], rel)


def _kmin_shown(expr: sp.Expr) -> Shown:
    return Shown(f"k_{{min}}(d) = {to_latex(expr)}", f"k_min(d) = {to_text(expr)}")


def _verdict(equal: bool | None) -> str:
    return {True: "holds", False: "fails", None: "undecided"}[equal]


# --- hypotheses ------------------------------------------------------------------------


def pursuit_sign(table: Sequence[tuple[str, str, str]]) -> int:
    """The sign Table 1 gives to ``Omega_F * phi``: +1, -1, or 0 if mixed or empty.

    Each row ``(distance, angle set, steering set)`` is read with the sides of
    :data:`ANGLE_SET_SIDE` and :data:`STEERING_SET_SIDE`.  Left is ``phi > 0`` by
    (11) in a CCW frame (:func:`fuzzytrack.proofs.derive.left_side_phi`), and turning left
    is ``Omega > 0`` by (4) (``thetadot = Omega``, theta CCW).  So a row's
    ``sign(Omega_F) * sign(phi)`` is the product of the sides.

    Parameters
    ----------
    table : sequence of (str, str, str)
        The rule table, ``(distance set, angle set, steering set)`` per row.

    Returns
    -------
    int
        +1, -1 or 0.
    """
    phi_left = int(sp.sign(left_side_phi()))  # +1: left is phi > 0
    omega_left = 1  # (4): thetadot = Omega, theta CCW, so a left turn has Omega > 0
    products = {
        ANGLE_SET_SIDE[angle] * phi_left * STEERING_SET_SIDE[steer] * omega_left
        for _, angle, steer in table
    }
    if products <= {0, 1} and 1 in products:
        return 1
    if products <= {0, -1} and -1 in products:
        return -1
    return 0


def hypotheses(table: Sequence[tuple[str, str, str]]) -> tuple[Finding, ...]:
    """The hypotheses of Theorem 1 and the ones its proof uses without saying.

    Parameters
    ----------
    table : sequence of (str, str, str)
        The rows of Table 1, e.g. :data:`fuzzytrack.controller.paper.TABLE_1`.

    Returns
    -------
    tuple of Finding
        One per hypothesis, checked.
    """
    sign = pursuit_sign(table)
    zero_rows = [
        f"{dist}/{angle}" for dist, angle, steer in table if steer == "z" and angle != "f"
    ]
    sign_verdict = {1: "convention", -1: "holds", 0: "fails"}[sign]
    sign_summary = {
        1: r"Table 1 steers towards the target: $\Omega_F = +k(d, \varphi)\, \varphi$ with "
        r"$k \geq 0$, so (19) holds only for a clockwise $\Omega$.",
        -1: "Table 1 has the sign of (19) under (4) and (11).",
        0: r"Table 1 gives $\Omega_F \varphi$ both signs: no $k > 0$ represents it.",
    }[sign]
    sign_note = {
        1: (
            "Table 1 steers towards the target: every row with the target on the right "
            "(rb, r, rf; phi < 0 by (11), since phi = +pi/2 for a target straight to the left) "
            "commands vr or r, a right turn (Omega < 0 by (4) with theta CCW). So Omega_F * phi "
            ">= 0 and the fuzzy law is Omega_F = +k(d, phi) phi with k >= 0. (19) with k > 0 "
            "is the pursuit law only if Omega is the clockwise rate: the convention of the "
            "printed (2) and of the +Omega in (18), not that of (4) and (14)-(16). Under (4) "
            "and (11), (19) turns the robot away from the target."
        ),
        -1: "Table 1 gives Omega_F * phi <= 0, consistent with (19) under (4) and (11).",
        0: "Table 1 gives Omega_F * phi of both signs: no k > 0 represents it.",
    }[sign]
    if zero_rows:
        sign_note += (
            " Table 1 commands z (straight) for a target off the heading in "
            + ", ".join(zero_rows)
            + ", so k(d, phi) is close to zero there: a uniform k_min > 0 is not given by "
            "the rules and must be checked on the fuzzy surface."
        )
    return (
        Finding(
            "nu_R > nu_T",
            "holds",
            Shown(r"\nu_R > \nu_T", "nu_R > nu_T"),
            Shown(r"\nu_R > \nu_T", "nu_R > nu_T"),
            "Needed: at phi = 0 the proof's bound is -lambda (nu_R - nu_T), negative only "
            "if nu_R > nu_T. (Section 3.2's practical considerations write nu_R >= nu_T, "
            "which is not enough.)",
            summary=(
                r"Needed: at $\varphi = 0$ the proof's bound is $-\lambda (\nu_R - \nu_T)$; the "
                r"paper's $\nu_R \geq \nu_T$ is not enough."
            ),
            label=r"$\nu_R > \nu_T$",
        ),
        Finding(
            "(19) follows from Lemma 1 (continuity)",
            "fails",
            _eq(Omega_F, -k * phi),
            _eq(Omega_F, sp.Function("F")(d, phi)),
            "Continuity of Omega_F = F(d, phi) does not give F = -k phi with k continuous and "
            "positive: F(d, 0) must vanish and F(d, phi)/phi must stay bounded as phi -> 0. "
            "Counterexample: F = sign(phi) sqrt(|phi|) is continuous, but F/phi = "
            "1/sqrt(|phi|) is unbounded at phi = 0. The left-right symmetry of the rules "
            "gives F(d, 0) = 0; the boundedness needs a Lipschitz surface near phi = 0.",
            summary=(
                r"Continuity of $\Omega_F = F(d, \varphi)$ does not bound $F/\varphi$ near "
                r"$\varphi = 0$ (for example $F = \operatorname{sign}(\varphi) \sqrt{|\varphi|}$)."
            ),
        ),
        Finding(
            "sign of (19) against Table 1, (4) and (11)",
            sign_verdict,
            _eq(Omega_F, -k * phi) + Shown(r", \; k > 0", ", k > 0"),
            _eq(Omega_F, sign * k * phi) + Shown(r", \; k \geq 0", ", k >= 0"),
            sign_note,
            summary=sign_summary,
        ),
        Finding(
            "robot speed V = nu_R",
            "fails",
            _eq(ddot, P.EQ18.rows[0].rhs),
            _eq(ddot, polar_rates().ddot),
            "(18) and the proof put the maximum speed nu_R where (4) has the actual speed V: "
            "they assume the robot always drives at top speed. The controller's velocity "
            "rule V = nu_R sat((d - d_s)/b) slows down near the safe distance (V = 0 at "
            "d = d_s), which is how the safe distance is kept; with V = nu_R it cannot be: at "
            "phi = 0, ddot <= -(nu_R - nu_T) < 0.",
            summary=(
                r"(18) and the proof put $\nu_R$ where (4) has $V$; the velocity rule gives $V = "
                "0$ at $d = d_s$."
            ),
            label=r"robot speed $V = \nu_R$",
        ),
        Finding(
            "a uniform k_min > 0",
            "fails",
            Shown(r"k(d, \varphi) \geq k_{min} > 0", "k(d, phi) >= k_min > 0"),
            _kmin_shown(kmin_paper()),
            "The theorem's hypotheses do not mention k_min; the proof needs k(d, phi) >= "
            "k_min(d), and the required k_min(d) grows like 1/d^2 as d -> 0 (see 'choice of "
            "lambda and k_min'). A Mamdani output is bounded (|dtheta| <= 45 deg), so "
            "k(d, phi) <= Omega_max/|phi| cannot meet it near d = 0.",
            summary=(
                r"The required $k_{min}(d)$ grows like $1/d^2$ as $d \to 0$, which a bounded "
                "fuzzy output cannot meet."
            ),
            label=r"a uniform $k_{min} > 0$",
        ),
        Finding(
            "domain d > 0, |phi| < pi/2",
            "fails",
            Shown(r"d > 0, \; |\varphi| < \pi/2", "d > 0, |phi| < pi/2"),
            Shown(r"d \geq d_s > 0", "d >= d_s > 0"),
            "(18) is stated for d > 0 and the bounds for |phi| < pi/2, but the proof never "
            "shows these sets are invariant, and the claimed limit d -> 0 is on the boundary "
            "of the domain, where phidot has the 1/d terms and phi itself (atan2(0, 0), "
            "'undefined' in (10)) does not exist.",
            summary=(
                r"The proof never shows this set invariant, and the claimed limit $d \to 0$ lies "
                r"on its boundary, where $\varphi$ is undefined."
            ),
            label=r"domain $d > 0$, $|\varphi| < \pi/2$",
        ),
        Finding(
            "LaSalle's principle applies",
            "fails",
            Shown(r"\dot{V}_L = \dot{V}_L(d, \varphi)", "Vdot_L = Vdot_L(d, phi)"),
            Shown(
                r"\dot{V}_L = \dot{V}_L(d, \varphi, \hat{\nu}_T(t), \Omega_T(t))",
                "Vdot_L = Vdot_L(d, phi, nuhat_T(t), Omega_T(t))",
            ),
            "LaSalle's invariance principle is for autonomous systems. The closed loop is "
            "driven by the target's motion nuhat_T(t), Omega_T(t), so it is non-autonomous; "
            "a time-varying version (Barbalat, LaSalle-Yoshizawa) would be needed.",
            summary=(
                "LaSalle's principle is for autonomous systems; the target's motion makes the "
                "loop time-varying."
            ),
        ),
    )


# --- the derivative of V_L -----------------------------------------------------------


def lyapunov_paper() -> sp.Expr:
    """The paper's candidate ``V_L = phi^2/2 + lambda d`` (dimensionless weight lambda [1/m]).

    Returns
    -------
    sympy.Expr
        ``V_L`` in ``d`` and ``phi``.
    """
    return P.PROOF_CANDIDATE.rows[0].rhs


def vdot_paper_true() -> sp.Expr:
    """``d V_L / dt`` along the correct dynamics, in ``(d, phi, V, Omega, w_r, w_t, lambda)``.

    Returns
    -------
    sympy.Expr
        The true derivative of ``V_L``.
    """
    rates = polar_rates()
    chain = P.PROOF_VDOT_CHAIN.rows[0].rhs
    return sp.expand(chain.subs({phidot: rates.phidot, ddot: rates.ddot}))


def vdot_from_printed_18_19() -> sp.Expr:
    """``phi phidot + lambda ddot`` with the printed (18) and ``Omega = Omega_F`` of (19).

    Returns
    -------
    sympy.Expr
        The derivative as the printed (18)-(19) give it.
    """
    ddot_18, phidot_18 = P.EQ18.rhs()
    omega_19 = P.EQ19.rows[0].rhs
    chain = P.PROOF_VDOT_CHAIN.rows[0].rhs
    return sp.expand(chain.subs({phidot: phidot_18, ddot: ddot_18}).subs(Omega, omega_19))


def _disturbances() -> dict[sp.Symbol, sp.Expr]:
    """The paper's disturbance symbols in terms of the derived ones."""
    return {nuhat_T: w_r, Omega_T: w_t / d}


def vdot_printed() -> sp.Expr:
    """The proof's printed ``V_L``-dot with ``nuhat_T = w_r`` and ``Omega_T = w_t / d``.

    Returns
    -------
    sympy.Expr
        The printed derivative in the symbols of the paper.
    """
    return P.PROOF_VDOT.rows[0].rhs.subs(_disturbances())


def bound_printed() -> sp.Expr:
    """The right side of the proof's bound, a function of ``(d, phi, k_min, lambda, ...)``.

    Returns
    -------
    sympy.Expr
        The bound the proof prints.
    """
    return P.PROOF_BOUND.rows[0].rhs


@cache
def kmin_paper(phi_max: sp.Expr = sp.oo) -> sp.Expr:
    """The least ``k_min`` making the proof's bound negative for ``0 < |phi| <= phi_max``.

    The bound is linear in ``k_min``: it is negative at ``u = |phi| > 0`` iff
    ``k_min > g(u) = nu_R/d + lambda nu_R/2 + nu_T/(d u) - lambda (nu_R - nu_T)/u^2``.
    ``g`` tends to ``-oo`` as ``u -> 0+`` and has one critical point ``u*``, a
    maximum (``g''(u*) < 0`` is checked for ``nu_R > nu_T``), so the supremum over
    ``(0, phi_max]`` is ``g(u*)`` if ``u* <= phi_max`` and ``g(phi_max)`` otherwise.

    Parameters
    ----------
    phi_max : sympy.Expr
        Range of ``|phi|``: ``oo`` (default) for all angles, ``pi/2`` for the
        proof's stated range.

    Returns
    -------
    sympy.Expr
        A function of ``d, lambda, nu_R, nu_T`` (requires ``nu_R > nu_T``).
    """
    u = sp.Symbol("u", positive=True)
    bound = sp.expand(bound_printed().subs(sp.Abs(phi), u).subs(phi, u))
    slope = bound.coeff(k_min)  # the bound is affine in k_min with slope -u^2 < 0
    if slope != -(u**2):
        raise ValueError(f"bound {bound} is not affine in k_min with slope -u^2")
    g = sp.expand((bound - slope * k_min) / u**2)  # bound < 0  <=>  k_min > g(u)
    (u_star,) = sp.solve(sp.numer(sp.together(sp.diff(g, u))), u)
    margin = sp.Symbol("delta", positive=True)  # nu_R = nu_T + delta
    curvature = sp.factor(sp.cancel(sp.diff(g, u, 2).subs(u, u_star).subs(nu_R, nu_T + margin)))
    if not curvature.is_negative:
        raise ValueError(f"critical point {u_star} of {g} is not a maximum")
    peak = sp.apart(sp.cancel(g.subs(u, u_star)), d)
    if phi_max == sp.oo:
        return peak
    edge = sp.apart(sp.cancel(g.subs(u, phi_max)), d)
    return sp.Piecewise((peak, u_star <= phi_max), (edge, True))


def _ineq_cos() -> Finding:
    """cos(phi) >= 1 - phi^2/2: convex remainder with a double zero at 0."""
    f = sp.cos(phi) - (1 - phi**2 / 2)
    f0, f1, f2 = f.subs(phi, 0), sp.diff(f, phi).subs(phi, 0), sp.diff(f, phi, 2)
    ok = f0 == 0 and f1 == 0 and sp.simplify(f2 - (1 - sp.cos(phi))) == 0
    use = sp.expand(-lam * nu_R * (1 - phi**2 / 2))
    return Finding(
        "cos(phi) >= 1 - phi^2/2",
        "holds" if ok else "undecided",
        P.PROOF_INEQ_COS.shown(),
        _eq(-lam * nu_R * sp.cos(phi), use, "<="),
        "Symbolic: f = cos(phi) - 1 + phi^2/2 has f(0) = f'(0) = 0 and f'' = 1 - cos(phi) >= 0, "
        "so f is convex with its minimum 0 at phi = 0: the inequality holds for every real phi, "
        "not only |phi| < pi/2. It is used in the right direction: multiplying by "
        "-lambda nu_R < 0 reverses it to -lambda nu_R cos(phi) <= -lambda nu_R + "
        "lambda nu_R phi^2/2, the terms that appear in the bound.",
        summary=(
            r"$\cos \varphi - 1 + \varphi^2/2$ is convex with its minimum 0 at $\varphi = 0$: "
            r"true for every real $\varphi$, used in the right direction."
        ),
        label=r"$\cos \varphi \geq 1 - \varphi^2/2$",
    )


def _ineq_sin() -> Finding:
    """phi sin(phi) <= phi^2: phi - sin(phi) has the sign of phi."""
    g = phi - sp.sin(phi)
    ok = g.subs(phi, 0) == 0 and sp.simplify(sp.diff(g, phi) - (1 - sp.cos(phi))) == 0
    return Finding(
        "phi sin(phi) <= phi^2",
        "holds" if ok else "undecided",
        P.PROOF_INEQ_SIN.shown(),
        _eq(nu_R / d * phi * sp.sin(phi), nu_R / d * phi**2, "<="),
        "Symbolic: phi^2 - phi sin(phi) = phi g(phi) with g = phi - sin(phi), g(0) = 0 and "
        "g' = 1 - cos(phi) >= 0, so g has the sign of phi and the product is >= 0 for every "
        "real phi. Used on +(nu_R/d) phi sin(phi) with nu_R/d > 0: the right direction.",
        summary=(
            r"$\varphi - \sin \varphi$ has the sign of $\varphi$: true for every real $\varphi$, "
            "used in the right direction."
        ),
        label=r"$\varphi \sin \varphi \leq \varphi^2$",
    )


def _ineq_disturbances() -> tuple[Finding, Finding]:
    """|phi Omega_T| <= nu_T/d |phi| and |lambda nuhat_T| <= lambda nu_T."""
    return (
        Finding(
            "|phi Omega_T| <= nu_T/d |phi|",
            "holds",
            P.PROOF_INEQ_OMEGA_T.shown(),
            _eq(sp.Abs(phi * w_t / d), nu_T / d * sp.Abs(phi), "<="),
            "From |Omega_T| = |w_t|/d <= nu_T/d (derived: w_r^2 + w_t^2 = |target velocity|^2 "
            "<= nu_T^2). Used as phi Omega_T <= (nu_T/d)|phi|: the right direction.",
            summary=r"From $|\Omega_T| = |w_t|/d \leq \nu_T/d$, used in the right direction.",
            label=r"$|\varphi \Omega_T| \leq (\nu_T/d) |\varphi|$",
        ),
        Finding(
            "|lambda nuhat_T| <= lambda nu_T",
            "holds",
            P.PROOF_INEQ_NUHAT.shown(),
            _eq(sp.Abs(lam * w_r), lam * nu_T, "<="),
            "From |nuhat_T| = |w_r| <= nu_T (same identity). Used as lambda nuhat_T <= "
            "lambda nu_T: the right direction.",
            summary=r"From $|\hat{\nu}_T| = |w_r| \leq \nu_T$, used in the right direction.",
            label=r"$|\lambda \hat{\nu}_T| \leq \lambda \nu_T$",
        ),
    )


def _bound_step() -> Finding:
    """The bound follows from the printed V_L-dot by the four inequalities."""
    gap = bound_printed() - P.PROOF_VDOT.rows[0].rhs
    pieces = (
        (k - k_min) * phi**2
        + nu_R / d * (phi**2 - phi * sp.sin(phi))
        + lam * nu_R * (sp.cos(phi) - 1 + phi**2 / 2)
        + (nu_T / d * sp.Abs(phi) - phi * Omega_T)
        + lam * (nu_T - nuhat_T)
    )
    c = compare(gap, pieces)
    return Finding(
        "V-dot bound from the inequalities",
        _verdict(c.equal),
        P.PROOF_BOUND.shown(),
        _eq(Vdot_L, P.PROOF_BOUND.rows[0].rhs, "<="),
        "Given the printed V-dot, bound - V-dot = (k - k_min) phi^2 + (nu_R/d)(phi^2 - "
        "phi sin phi) + lambda nu_R (cos phi - 1 + phi^2/2) + ((nu_T/d)|phi| - phi Omega_T) + "
        f"lambda (nu_T - nuhat_T) ({c.describe()}); every term is >= 0 by k >= k_min and the "
        "four inequalities. So this step is correct, for every phi, given its premise.",
        summary=(
            r"Bound minus $\dot{V}_L$ is a sum of terms each $\geq 0$ by $k \geq k_{min}$ and "
            "the four inequalities: correct, given its premise."
        ),
        label=r"$\dot{V}_L$ bound from the inequalities",
    )


def _choice_step() -> Finding:
    """Choosing lambda and a constant k_min: impossible uniformly in d."""
    kmin_all = kmin_paper()
    (_, near), (edge, _) = kmin_paper(sp.pi / 2).args
    small_d = sp.limit(kmin_all * d**2, d, 0)
    return Finding(
        "choice of lambda and k_min",
        "fails",
        Shown(r"\text{choose } \lambda, k_{min} \text{ large}", "choose lambda, k_min large"),
        _kmin_shown(kmin_all),
        "Derived: the bound is negative for every phi iff k_min > k_min(d) = "
        f"{to_text(kmin_all)}. On the stated range |phi| <= pi/2 the threshold is the same "
        f"where {to_text(near)} (in particular near d = 0) and {to_text(edge)} beyond. "
        f"k_min(d) d^2 -> {to_text(small_d)} as d -> 0, so no constant k_min works for all "
        "d > 0, and a larger lambda raises the threshold (the lambda nu_R/2 term) while "
        "it lowers the nu_T^2/(4 lambda (nu_R - nu_T) d^2) term: 'lambda and k_min "
        "sufficiently large' is not a consistent choice. A bounded fuzzy output "
        "(|Omega_F| <= Omega_max, so k <= Omega_max/|phi|) cannot exceed nu_R/d at small d.",
        summary=(
            rf"The bound is negative for every $\varphi$ iff $k_{{min}} > {to_latex(kmin_all)}$, "
            r"which grows like $1/d^2$ as $d \to 0$: no constant $k_{min}$ works."
        ),
        label=r"choice of $\lambda$ and $k_{min}$",
    )


def final_bound_counterexample() -> dict[sp.Symbol, sp.Basic]:
    """A point where the printed V-dot is positive although |Omega_F| <= Omega_max.

    Steering is bounded (|Omega_F| = k |phi| <= Omega_max); at ``phi = 1`` and the
    worst disturbances the printed V-dot is at least
    ``(nu_R/d) sin 1 - Omega_max + (nu_T/d) - lambda nu_R cos 1 + lambda nu_T``.

    Returns
    -------
    dict of sympy.Symbol to sympy.Basic
        Exact values of the symbols at that point.
    """
    return {
        d: sp.Rational(1, 10),
        phi: sp.Integer(1),
        k: sp.pi / 2,  # k |phi| = Omega_max = K_omega * 45 deg with K_omega = 2
        lam: sp.Integer(1),
        nu_R: sp.Integer(1),
        nu_T: sp.Rational(1, 2),
        nuhat_T: sp.Rational(1, 2),
        Omega_T: sp.Integer(5),  # nu_T / d
    }


def _final_step() -> Finding:
    """V-dot <= -c1 phi^2 - c2: contradicts the existence of any equilibrium."""
    point = final_bound_counterexample()
    value = at(P.PROOF_VDOT.rows[0].rhs, point)
    return Finding(
        "final bound",
        "fails",
        P.PROOF_FINAL.shown(),
        _eq(Vdot_L, bound_printed().subs(k_min, k), "<="),
        "A bound V-dot <= -c2 < 0 everywhere cannot hold at an equilibrium, and it would "
        "give V_L(t) <= V_L(0) - c2 t, hence d(t) <= (V_L(0) - c2 t)/lambda: the robot "
        "reaches d = 0 (collision, and the singularity of (18)) by t = V_L(0)/c2. Nor does "
        "it follow for a bounded steering law: at "
        f"{format_point(point)} (k |phi| = pi/2 rad/s, the output bound for K_omega = 2 and "
        f"45 deg) the printed V-dot equals {to_text(value)} = {float(value):.4g} > 0. With the "
        "real velocity rule V = nu_R sat((d - d_s)/b) it fails even at the rest point: at "
        "d = d_s, phi = 0 (V = 0) and a receding target (w_r = nu_T), V_L-dot = "
        f"{to_text(vdot_paper_true().subs({V: 0, phi: 0, w_r: nu_T, w_t: 0}))} > 0.",
        summary=(
            r"$\dot{V}_L \leq -c_2 < 0$ everywhere excludes any equilibrium and drives $d$ to 0 "
            "in finite time; a bounded steering law violates it."
        ),
    )


def _lasalle_step() -> Finding:
    """The invariant set {V-dot = 0}."""
    return Finding(
        "LaSalle",
        "fails",
        Shown(
            r"\{\dot{V}_L = 0\} \supseteq \{(d, \varphi) = (0, 0)\}",
            "{Vdot_L = 0} contains {(d, phi) = (0, 0)}",
        ),
        Shown(
            r"\{\dot{V}_L = 0\} = \emptyset \text{ under the final bound}",
            "{Vdot_L = 0} is empty under the final bound",
        ),
        "Under the claimed bound V-dot <= -c1 phi^2 - c2 < 0 the set {V-dot = 0} is empty, "
        "not {(0, 0)}; (0, 0) is not in the domain d > 0 of (18) and phi is undefined there "
        "((10): atan2(0, 0)). LaSalle's principle also needs an autonomous system, and the "
        "target's motion makes it time-varying.",
        summary=(
            r"Under the claimed bound $\{\dot{V}_L = 0\}$ is empty, not $\{(0, 0)\}$, and $(0, "
            "0)$ is outside the domain $d > 0$."
        ),
    )


def _vdot_steps() -> tuple[Finding, ...]:
    """The printed derivative against three computations."""
    printed = vdot_printed()
    from_18_19 = vdot_from_printed_18_19().subs(_disturbances())
    c_18 = compare(printed, from_18_19)
    true_19 = vdot_paper_true().subs(Omega, P.EQ19.rows[0].rhs)
    c_true = compare(printed.subs(nu_R, V), true_19)
    true_pursuit = vdot_paper_true().subs(Omega, k * phi)
    c_pursuit_vr = compare(printed.subs(nu_R, V), true_pursuit)
    c_pursuit = compare(printed, true_pursuit)
    witness = {d: 2, phi: sp.pi / 2, k: 1, lam: 1, nu_R: 1, w_r: 0, w_t: 0}
    return (
        Finding(
            "V-dot chain rule",
            "holds",
            P.PROOF_VDOT_CHAIN.shown(),
            P.PROOF_VDOT_CHAIN.shown(),
            "d/dt (phi^2/2 + lambda d) = phi phidot + lambda ddot (chain rule).",
            summary=r"$\dot{V}_L = \varphi \dot{\varphi} + \lambda \dot{d}$.",
            label=r"$\dot{V}_L$ by the chain rule",
        ),
        Finding(
            "V-dot from the printed (18) and (19)",
            _verdict(c_18.equal),
            P.PROOF_VDOT.shown(),
            _eq(Vdot_L, from_18_19),
            "The proof says it substitutes (18) and (19), but doing so gives "
            f"{to_text(from_18_19)}; printed - substituted = "
            f"{to_text(sp.factor(c_18.difference[0]))}. At {format_point(witness)}: printed "
            f"{to_text(at(printed, witness))}, from (18)+(19) "
            f"{to_text(at(from_18_19, witness))}. The sign errors of (18) (+Omega) and (19) "
            "(-k phi) cancel in the -k phi^2 term, but the -(nu_R/d) sin(phi) of (18) would give "
            "-(nu_R/d) phi sin(phi); the printed +(nu_R/d) phi sin(phi) silently uses the "
            "correct sign of (16).",
            summary=(
                r"Substituting them does not give the printed $\dot{V}_L$, which silently uses "
                "the correct sign of (16)."
            ),
            label=r"$\dot{V}_L$ from the printed (18) and (19)",
        ),
        Finding(
            "V-dot against the correct dynamics with (19) as printed",
            _verdict(c_true.equal),
            P.PROOF_VDOT.shown(),
            _eq(Vdot_L, true_19),
            "With the correct (12), (16) and Omega = Omega_F = -k phi (the printed (19), Omega "
            "CCW as in (4)) the derivative has +k phi^2: the law pushes phi away from 0. "
            "printed - correct (even with nu_R = V) = "
            f"{to_text(sp.factor(c_true.difference[0]))}.",
            summary=(
                r"With $\Omega_F = -k \varphi$ the derivative has $+k \varphi^2$: the law pushes "
                r"$\varphi$ away from 0."
            ),
            label=r"$\dot{V}_L$ along the correct dynamics with (19) as printed",
        ),
        Finding(
            "V-dot against the correct dynamics with Omega_F = +k phi",
            _verdict(c_pursuit_vr.equal),
            P.PROOF_VDOT.shown(),
            _eq(Vdot_L, true_pursuit),
            "With Table 1's sign (Omega_F = +k phi) and the correct dynamics, the printed "
            f"V-dot is right exactly when V = nu_R (printed with nu_R = V: "
            f"{c_pursuit_vr.describe()}); for V != nu_R the difference is "
            f"{to_text(sp.factor(c_pursuit.difference[0]))}. So the printed V-dot is the "
            "derivative for a robot always at top speed, which the safe distance excludes "
            "(verdict 'holds' for this comparison only).",
            summary=(
                r"The printed $\dot{V}_L$ is right exactly when $V = \nu_R$, a robot always at "
                "top speed (the verdict of this comparison only)."
            ),
            label=r"$\dot{V}_L$ along the correct dynamics with $\Omega_F = +k \varphi$",
        ),
    )


@cache
def steps() -> tuple[Finding, ...]:
    """Every step of the proof, checked, in the paper's order.

    Returns
    -------
    tuple of Finding
        One per step.
    """
    return (
        Finding(
            "Lyapunov candidate",
            "holds",
            P.PROOF_CANDIDATE.shown(),
            P.PROOF_CANDIDATE.shown(),
            "V_L >= 0 on d >= 0 and V_L = 0 only at (d, phi) = (0, 0): positive definite about "
            "the origin. But its minimum is the collision d = 0, not the tracking point "
            "(d, phi) = (d_s, 0) the controller is built for, so at best it can certify "
            "convergence to a collision. (Its phi^2 is continuous across the wrap phi = +-pi.)",
            summary=(
                r"Positive definite about $(d, \varphi) = (0, 0)$, a collision, not the tracking "
                "point $(d_s, 0)$."
            ),
            label=r"Lyapunov candidate $V_L = \varphi^2/2 + \lambda d$",
        ),
        *_vdot_steps(),
        _ineq_cos(),
        _ineq_sin(),
        *_ineq_disturbances(),
        _bound_step(),
        _choice_step(),
        _final_step(),
        _lasalle_step(),
    )


def rest_point_with_velocity_rule() -> tuple[sp.Expr, sp.Expr]:
    """``(ddot, phidot)`` at ``(d_s, 0)`` under ``V = nu_R sat((d - d_s)/b)``, target still.

    Returns
    -------
    ddot, phidot : sympy.Expr
        The rates at the rest point [m/s, rad/s].
    """
    rates = polar_rates()
    sat = sp.Min(1, sp.Max(-1, (d - d_s) / b))
    subs = {V: nu_R * sat, Omega: k * phi, w_r: 0, w_t: 0}
    return tuple(
        sp.simplify(r.subs(subs).subs({d: d_s, phi: 0})) for r in (rates.ddot, rates.phidot)
    )


def conclusion() -> Finding:
    """Theorem 1's conclusion ``d -> 0, phi -> 0``.

    Returns
    -------
    Finding
        The verdict on the conclusion.
    """
    rest = rest_point_with_velocity_rule()
    return Finding(
        "conclusion",
        "fails",
        P.THEOREM1_CLAIM.shown(),
        Shown(
            r"\text{rest point } (d, \varphi) = (d_s, 0), \; d_s > 0",
            "rest point (d, phi) = (d_s, 0), d_s > 0",
        ),
        "The claim d -> 0 contradicts the paper's own design goal: the controller keeps the "
        "safe distance d_s > 0 (section 4: it 'maintains the prescribed safe distance'); "
        "d -> 0 is a collision. With the real velocity rule V = nu_R sat((d - d_s)/b) and "
        f"Omega = k phi, (ddot, phidot) at (d_s, 0) with a still target = {to_text(rest)}: "
        "(d_s, 0) is the rest point, and (0, 0) is not (it is not even in the domain: the "
        "1/d terms of (16) are singular and phi is undefined at d = 0). The proof's steps "
        "fail at the V-dot substitution, the choice of k_min, the final bound and LaSalle. "
        "See 'corrected' for a statement that holds.",
        summary=(
            r"With the velocity rule and $\Omega = k \varphi$ the rest point is $(d_s, 0)$: "
            r"$d \to 0$ is a collision, and $(0, 0)$ is outside the domain."
        ),
        label=r"$d \to 0$, $\varphi \to 0$",
    )
