"""Equation-by-equation verdicts: the paper as printed against the derivation.

Each function ``eqN`` (and each relation function) compares a transcription of
:mod:`fuzzytrack.proofs.printed` with a result of :mod:`fuzzytrack.proofs.derive` through
:func:`fuzzytrack.proofs.compare.compare` and returns a :class:`Verdict`:

``holds``
    symbolically identical (the note says if only shown numerically);
``fails``
    a counterexample point is given, with both values, and the corrected
    expression is the ``derived`` field;
``convention``
    false as printed, true under a different sign or labelling convention (named);
``undecided``
    neither could be shown.

Where the paper uses a symbol that the derivation does not have (its undefined
``nu``, its disturbances ``nuhat_T`` and ``Omega_T``), the note states the
identification used: ``nu = V``, ``nuhat_T = w_r``, ``Omega_T = w_t / d`` with
``(w_r, w_t)`` the target velocity in the line-of-sight frame.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache

import sympy as sp
from fuzzytrack.proofs import derive as D
from fuzzytrack.proofs import printed as P
from fuzzytrack.proofs.compare import Comparison, at, compare, format_point
from fuzzytrack.proofs.printed import Shown, shown_rows
from fuzzytrack.proofs.symbols import (
    Delta_x,
    Delta_y,
    Omega,
    Omega_F,
    Omega_L,
    Omega_R,
    Omega_T,
    V,
    beta,
    d,
    d_x,
    d_y,
    ddot,
    ell,
    k,
    nu,
    nu_R,
    nu_T,
    nu_x,
    nu_y,
    nuhat_T,
    phi,
    phidot,
    psi,
    r_w,
    theta,
    theta_T,
    to_latex,
    to_text,
    w_r,
    w_t,
    x,
    x_T,
    y,
    y_T,
)
from fuzzytrack.proofs.theorem1 import pursuit_sign

__all__ = [
    "VERDICTS",
    "Verdict",
    "equations",
    "relations",
]

VERDICTS = ("holds", "fails", "convention", "undecided")


@dataclass(frozen=True)
class Verdict:
    """The verdict on one printed equation or relation.

    Attributes
    ----------
    key : str
        ``"(12)"`` or the relation's name (as in :mod:`fuzzytrack.proofs.printed`).
    verdict : {"holds", "fails", "convention", "undecided"}
    printed : Shown
        The transcription (LaTeX and plain text).
    derived : Shown
        The derived (for ``fails``: corrected) statement.
    note : str
        How it was decided; the identification, convention or counterexample.
    witness : mapping or None
        For ``fails`` and ``convention``: the counterexample point.
    difference : Shown or None
        derived - printed, simplified by sympy, after the identifications the note
        names (row by row for several rows; ``0`` where they agree); None where no
        expression is compared (a claim in words, a definition decided by inspection, a
        range, a bound, a choice between readings).
    summary : str
        The note in one sentence, for a table: text with its formulas as ``$...$``
        LaTeX (the note, plain text, holds the full reasoning).
    label : str
        The key as text with its formulas as ``$...$`` LaTeX (a relation's
        ``"$\\theta + \\varphi - \\beta = \\pi$"``); empty where the key has no formula.
    """

    key: str
    verdict: str
    printed: Shown
    derived: Shown
    note: str
    witness: Mapping[sp.Symbol, sp.Basic] | None = None
    difference: Shown | None = None
    summary: str = ""
    label: str = ""

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict {self.verdict!r} is not one of {VERDICTS}")
        if not self.summary:
            raise ValueError(f"verdict on {self.key} has no summary")

    def as_dict(self) -> dict[str, str | None]:
        """The JSON form ``{"verdict", "printed", "derived", "difference", "note",
        "summary", "label"}`` (LaTeX; ``difference`` None where not compared)."""
        return {
            "verdict": self.verdict,
            "printed": self.printed.latex,
            "derived": self.derived.latex,
            "difference": None if self.difference is None else self.difference.latex,
            "note": self.note,
            "summary": self.summary,
            "label": self.label,
        }


# --- helpers -------------------------------------------------------------------------


def _lhs(item: P.Printed) -> list[sp.Basic]:
    return [row.lhs for row in item.rows]


def _verdict(c: Comparison) -> str:
    return {True: "holds", False: "fails", None: "undecided"}[c.equal]


def _values(printed: sp.Basic, derived: sp.Basic, point: Mapping[sp.Symbol, sp.Basic]) -> str:
    """``at <point>: printed = .., derived = ..`` with exact values; they must differ."""
    a, b = at(printed, point), at(derived, point)
    if sp.simplify(sp.Matrix([a]) - sp.Matrix([b])) == sp.zeros(*sp.Matrix([a]).shape):
        raise ValueError(f"{point} is not a counterexample: both sides are {a}")
    return f"at {format_point(point)}: printed {to_text(a)}, derived {to_text(b)}"


def _counterexample(
    printed: sp.Basic, derived: sp.Basic, c: Comparison, point: Mapping[sp.Symbol, sp.Basic]
) -> tuple[str, Mapping[sp.Symbol, sp.Basic]]:
    """A readable counterexample at ``point`` (or at the random witness if it is not one)."""
    try:
        return _values(printed, derived, point), point
    except ValueError:
        return _values(printed, derived, c.witness), c.witness


def _in_beta(expr: sp.Expr) -> sp.Expr:
    """``expr`` with ``Delta = d (cos beta, sin beta)``, then ``cos^2 + sin^2 = 1``."""
    expr = sp.together(expr.subs({Delta_x: d * sp.cos(beta), Delta_y: d * sp.sin(beta)}))
    return sp.cancel(sp.expand(expr).subs(sp.cos(beta) ** 2, 1 - sp.sin(beta) ** 2))


#: The difference of two sides that agree.
_ZERO = Shown("0", "0")


def _gap_rows(rows: Sequence[sp.Expr]) -> Shown:
    """derived - printed, given row by row, simplified and factored by sympy."""
    simple = [sp.factor(sp.simplify(row)) for row in rows]
    if all(row == 0 for row in simple):
        return _ZERO
    expr = simple[0] if len(simple) == 1 else sp.Matrix(simple)
    return Shown(to_latex(expr), to_text(expr))


def _gap(c: Comparison) -> Shown:
    """derived - printed for ``c = compare(printed, derived)``: ``0`` if they are equal.

    Equal includes "shown only numerically" (:meth:`Comparison.describe`), where sympy
    left a difference it could not reduce to zero.
    """
    return _ZERO if c.equal else _gap_rows([-row for row in c.difference])


def _difference(c: Comparison) -> str:
    rows = [to_text(sp.factor(diff)) for diff in c.difference]
    return rows[0] if len(rows) == 1 else "(" + ", ".join(rows) + ")"


# --- section 2.1 ----------------------------------------------------------------------


def eq1() -> Verdict:
    """(1) the forward speed from the wheel speeds."""
    derived = D.wheel_kinematics().V
    c = compare(P.EQ1.rows[0].rhs, derived)
    return Verdict(
        "(1)",
        _verdict(c),
        P.EQ1.shown(),
        shown_rows([V], [derived]),
        "Derived from two wheels rolling without slipping at +-l/2 along the robot's left "
        f"axis (derive.wheel_kinematics); {c.describe()}. The forward speed does not depend "
        "on the turning convention.",
        difference=_gap(c),
        summary=r"Two wheels rolling without slipping at $\pm l/2$ give this $V$ exactly.",
    )


def eq2() -> Verdict:
    """(2) the turn rate from the wheel speeds: sign convention."""
    derived = D.wheel_kinematics().Omega
    printed = P.EQ2.rows[0].rhs
    c = compare(printed, derived)
    clockwise = compare(printed, -derived)
    swapped = compare(
        printed, derived.subs({Omega_L: Omega_R, Omega_R: Omega_L}, simultaneous=True)
    )
    point = {Omega_L: 0, Omega_R: 1, r_w: sp.Rational(1, 10), ell: sp.Rational(4, 5)}
    text, point = _counterexample(printed, derived, c, point)
    verdict = _verdict(c)
    if c.equal is False and (clockwise.equal or swapped.equal):
        verdict = "convention"
    return Verdict(
        "(2)",
        verdict,
        P.EQ2.shown(),
        shown_rows([Omega], [derived]),
        "With theta counter-clockwise (docs/design.md, and (4) thetadot = Omega), the rolling "
        f"wheels give Omega = {to_text(derived)}; printed - derived = {_difference(c)}. "
        f"The printed sign holds if Omega is the clockwise rate ({clockwise.describe()}) or "
        f"if the wheel labels are swapped ({swapped.describe()}). Counterexample {text} "
        "(the paper's r_w = 10 cm, l = 80 cm; right wheel faster turns the robot left). "
        "Section 4 recovers the wheel speeds from (1)-(2), so with the printed sign every "
        "steering command would be executed mirrored; controller/tracking.py uses the "
        "derived sign.",
        point,
        difference=_gap(c),
        summary=(
            r"With $\theta$ counter-clockwise, as in (4), the printed sign is that of the "
            "clockwise turn rate (or of swapped wheel labels)."
        ),
    )


def eq3() -> Verdict:
    """(3) the state equation in general form."""
    return Verdict(
        "(3)",
        "holds",
        P.EQ3.shown(),
        shown_rows([sp.Symbol("Xdot")], [D.unicycle()]),
        "(3) only names the vector field f; (4)-(5) give it, f = G(theta) (V, Omega). "
        "Nothing to contradict (decided by inspection, no computation).",
        summary=r"(3) only names the vector field $f$, which (4)-(5) give (by inspection).",
    )


def eq4() -> Verdict:
    """(4) the unicycle model, from the wheel kinematics."""
    wheels = D.wheel_kinematics()
    field = D.unicycle()
    derived = sp.Matrix([wheels.velocity[0], wheels.velocity[1], Omega])
    printed = sp.Matrix(P.EQ4.rhs()).subs(V, wheels.V)
    c = compare(printed, derived)
    return Verdict(
        "(4)",
        _verdict(c),
        P.EQ4.shown(),
        shown_rows(_lhs(P.EQ4), list(field)),
        "(4) is the model and an input of the derivation. It agrees with the rolling-wheel "
        "kinematics: the axle midpoint moves at V (cos theta, sin theta) with V from (1), "
        f"and thetadot = Omega is the CCW turn rate ({c.describe()}).",
        difference=_gap(c),
        summary=(
            r"The rolling-wheel kinematics give (4), with $\dot{\theta} = \Omega$ the "
            "counter-clockwise turn rate."
        ),
    )


def eq5() -> Verdict:
    """(5) the matrix form of (4)."""
    printed = P.EQ5.rows[0].rhs.doit()
    c = compare(printed, D.unicycle())
    return Verdict(
        "(5)",
        _verdict(c),
        P.EQ5.shown(),
        shown_rows([P.EQ5.rows[0].lhs], [D.unicycle()]),
        f"The matrix product equals the right side of (4) ({c.describe()}).",
        difference=_gap(c),
        summary="The matrix product equals the right side of (4).",
    )


def eq6() -> Verdict:
    """(6) the nonholonomic constraint, from (4)."""
    along = D.nonholonomic_constraint()
    lateral = D.wheel_kinematics().lateral
    c = compare(sp.Matrix([along, lateral]), sp.zeros(2, 1))
    return Verdict(
        "(6)",
        _verdict(c),
        P.EQ6.shown(),
        shown_rows([P.EQ6.rows[0].lhs.doit()[0]], [0]),
        "Substituting (4) into -sin(theta) xdot + cos(theta) ydot gives "
        f"{to_text(along)}, and the rolling wheels give a lateral velocity {to_text(lateral)} "
        f"({c.describe()}).",
        difference=_gap(c),
        summary=(
            r"Substituting (4) gives $-\dot{x} \sin \theta + \dot{y} \cos \theta = 0$, and the "
            "rolling wheels have no lateral velocity."
        ),
    )


# --- section 2.2 ----------------------------------------------------------------------


def eq7() -> Verdict:
    """(7) the target model."""
    return Verdict(
        "(7)",
        "holds",
        P.EQ7.shown(),
        Shown(
            r"\|\dot{r}\| = \sqrt{\nu_x^2 + \nu_y^2} \leq \nu_T \text{ (an input)}",
            "|rdot| = sqrt(nu_x^2 + nu_y^2) <= nu_T (an input)",
        ),
        "(7) is the target model and an input of the derivation (decided by inspection). "
        "The text's 'nu_x and nu_y are both bounded' follows: |nu_x|, |nu_y| <= "
        "sqrt(nu_x^2 + nu_y^2) <= nu_T. Note that nu_T is an upper bound on the target's "
        "speed, not the speed itself.",
        summary=(
            r"The target model, an input of the derivation: $\nu_T$ bounds the target's speed "
            "(by inspection)."
        ),
    )


def eq8() -> Verdict:
    """(8) the distance."""
    derived = P.EQ11.rows[0].rhs
    c = compare(P.EQ8.rows[0].rhs, derived)
    return Verdict(
        "(8)",
        _verdict(c),
        P.EQ8.shown(),
        shown_rows([d], [derived]),
        f"Same as the d of (11) ({c.describe()}).",
        difference=_gap(c),
        summary=r"The same $d$ as in (11).",
    )


def eq9() -> Verdict:
    """(9) the bearing angle: absolute value and orientation."""
    printed = P.EQ9.rows[2].rhs.subs({d_x: x - x_T, d_y: y - y_T})
    derived = D.bearing()
    c = compare(printed, derived)
    point = {x: 0, y: 0, x_T: -1, y_T: 1}
    text, point = _counterexample(printed, derived, c, point)
    atan2_reading = sp.atan2(y - y_T, x - x_T)
    opposite = compare(sp.cos(atan2_reading - derived), sp.Integer(-1))
    return Verdict(
        "(9)",
        _verdict(c),
        P.EQ9.shown(),
        shown_rows([beta], [derived]),
        "As the bearing from the robot to the target, which is atan2(y_T - y, x_T - x) (the "
        "psi of (11)), (9) is wrong: arctan|d_y/d_x| lies in [0, pi/2], a reference angle "
        f"that loses the quadrant. Counterexample {text} (target at "
        "the robot's upper left). Even the four-quadrant reading the text recommends, "
        "atan2(d_y, d_x) with d_x = x - x_T, d_y = y - y_T, points from the target to the "
        "robot: it differs from the bearing by pi (cos of the difference = -1; "
        f"{opposite.describe()}).",
        point,
        difference=_gap(c),
        summary=(
            r"$\arctan|d_y/d_x|$ lies in $[0, \pi/2]$ and loses the quadrant; even "
            r"$\operatorname{atan2}(d_y, d_x)$ points from the target to the robot."
        ),
    )


def eq10() -> Verdict:
    """(10) the four-quadrant arctangent, branch by branch."""
    Y = sp.Symbol("Y", real=True)
    branches = {
        "x > 0": (sp.Symbol("X", positive=True), Y),
        "y >= 0, x < 0": (sp.Symbol("X", negative=True), sp.Symbol("Y", nonnegative=True)),
        "y < 0, x < 0": (sp.Symbol("X", negative=True), sp.Symbol("Y", negative=True)),
        "y > 0, x = 0": (sp.Integer(0), sp.Symbol("Y", positive=True)),
        "y < 0, x = 0": (sp.Integer(0), sp.Symbol("Y", negative=True)),
    }
    checks = []
    for name, (xb, yb) in branches.items():
        printed = P.ATAN2_PIECEWISE.subs({x: xb, y: yb})
        checks.append((name, compare(printed, sp.atan2(yb, xb))))
    origin = P.ATAN2_PIECEWISE.subs({x: 0, y: 0})
    all_ok = all(c.equal for _, c in checks) and origin is sp.nan
    failed = [name for name, c in checks if not c.equal]
    return Verdict(
        "(10)",
        "holds" if all_ok else "fails",
        P.EQ10.shown(),
        shown_rows([sp.Function("atan2")(y, x)], [sp.arg(x + sp.I * y)])
        + Shown(r" \in (-\pi, \pi]", " in (-pi, pi]"),
        "atan2(y, x) is the principal argument of x + i y. Compared branch by branch with "
        "sympy's atan2 (whose branch is chosen by the sign assumptions of its arguments): "
        "every branch simplifies to zero difference, and (0, 0) is undefined in both. "
        "Values lie in (-pi, pi]." + (f" Failed branches: {failed}." if failed else ""),
        difference=_ZERO if all_ok else None,
        summary=(
            r"$\operatorname{atan2}(y, x)$ is the principal argument of $x + i y$, branch by "
            "branch."
        ),
    )


def eq11() -> Verdict:
    """(11) the definitions of d and phi."""
    return Verdict(
        "(11)",
        "holds",
        P.EQ11.shown(),
        shown_rows(_lhs(P.EQ11), P.EQ11.rhs()),
        "(11) defines the error variables and is an input of the derivation (decided by "
        "inspection). r - X means the position part of X. As printed phi is not wrapped, "
        "so the claimed range (-pi, pi] needs phi = wrap(...) (relation 'phi in (-pi, pi]'); "
        "the wrap does not change phidot.",
        difference=_ZERO,
        summary=(
            r"The definitions of $d$ and $\varphi$, an input of the derivation (by inspection); "
            r"the range $(-\pi, \pi]$ needs a wrap."
        ),
    )


# --- section 3.1 ----------------------------------------------------------------------


def eq12() -> Verdict:
    """(12) ddot, with nu = V and nuhat_T = w_r."""
    rates = D.polar_rates()
    printed = P.EQ12.rows[0].rhs
    c = compare(printed.subs({nu: V, nuhat_T: w_r}), rates.ddot)
    as_nu_r = compare(printed.subs({nu: nu_R, nuhat_T: w_r}), rates.ddot)
    return Verdict(
        "(12)",
        _verdict(c),
        P.EQ12.shown(),
        shown_rows([ddot], [rates.ddot]),
        "The chain rule through d = |r - X| along (4) and (7), in (d, phi), gives "
        f"ddot = {to_text(rates.robot_ddot)} + {to_text(rates.target_ddot)}, where w_r is "
        "the target velocity along the robot -> target line: exactly the paper's nuhat_T. "
        f"With the paper's undefined nu read as the actual speed V: {c.describe()}. "
        "(Read as nu_R, as in (18), it would hold only when V = nu_R: "
        f"printed - derived = {_difference(as_nu_r)}.)",
        difference=_gap(c),
        summary=(
            r"The chain rule along (4) and (7) gives (12) with $\nu = V$ and $\hat{\nu}_T = "
            "w_r$, the target's radial velocity."
        ),
    )


def eq13() -> Verdict:
    """(13) the bound on ddot."""
    rates = D.polar_rates()
    gap = sp.expand(P.EQ13.rows[0].rhs.subs(nu, V) - rates.ddot)
    norm = D.disturbance_norm()
    ok = gap == nu_T - w_r and norm == 0
    return Verdict(
        "(13)",
        "holds" if ok else "undecided",
        P.EQ13.shown(),
        shown_rows([ddot], [-V * sp.cos(phi) + nu_T], "<="),
        f"With nu = V, right side - ddot = {to_text(gap)} >= 0, because w_r^2 + w_t^2 equals "
        "the squared target speed (w_r^2 + w_t^2 - nu_x^2 - nu_y^2 simplifies to "
        f"{to_text(norm)}), so |w_r| <= nu_T by (7).",
        difference=_gap_rows([-V * sp.cos(phi) + nu_T - P.EQ13.rows[0].rhs.subs(nu, V)]),
        summary=(
            r"With $\nu = V$ the right side exceeds $\dot{d}$ by $\nu_T - w_r \geq 0$, since "
            r"$|w_r| \leq \nu_T$ by (7)."
        ),
    )


def eq14() -> Verdict:
    """(14) phidot in Cartesian coordinates: nu_R where V belongs."""
    rates = D.cartesian_rates()
    target_speed = {nu_x: nu_T * sp.cos(theta_T), nu_y: nu_T * sp.sin(theta_T)}
    derived = rates.phidot.subs(target_speed)
    printed = P.EQ14.rows[0].rhs
    c = compare(printed, derived)
    at_top_speed = compare(printed.subs(nu_R, V), derived)
    point = {Delta_x: 1, Delta_y: 1, theta: 0, V: sp.Rational(1, 2), nu_R: 1, nu_T: 0}
    point |= {Omega: 0, theta_T: 0}
    text, point = _counterexample(printed, derived, c, point)
    return Verdict(
        "(14)",
        _verdict(c),
        P.EQ14.shown(),
        shown_rows([phidot], [rates.phidot]),
        "(14) uses the maximum speed nu_R where the robot's actual speed V belongs. The chain "
        "rule through atan2 along (4) and (7) gives its structure, (Delta_x Deltadot_y - "
        "Delta_y Deltadot_x)/(Delta_x^2 + Delta_y^2) - Omega, but the robot's velocity is "
        "V (cos theta, sin theta), not nu_R (cos theta, sin theta): "
        f"printed - derived = {_difference(c)}. It holds only when V = nu_R "
        f"({at_top_speed.describe()} there), i.e. when the robot drives at top speed. "
        f"Counterexample {text}. (Reading nu_T (cos theta_T, sin theta_T) as the target "
        "velocity also takes its speed to be the bound nu_T; the corrected form uses the "
        "velocity (nu_x, nu_y).)",
        point,
        difference=_gap(c),
        summary=(
            r"The maximum speed $\nu_R$ stands where the actual speed $V$ belongs: (14) holds "
            r"only at $V = \nu_R$."
        ),
    )


def eq15() -> Verdict:
    """(15) = (14) with Delta = d (cos beta, sin beta)."""
    rates = D.cartesian_rates()
    target_speed = {nu_x: nu_T * sp.cos(theta_T), nu_y: nu_T * sp.sin(theta_T)}
    derived = _in_beta(rates.phidot.subs(target_speed))
    printed = P.EQ15.rows[0].rhs
    c = compare(printed, derived)
    at_top_speed = compare(printed.subs(nu_R, V), derived)
    point = {d: 1, beta: sp.pi / 2, theta: 0, V: sp.Rational(1, 2), nu_R: 1, nu_T: 0}
    point |= {Omega: 0, theta_T: 0}
    text, point = _counterexample(printed, derived, c, point)
    corrected = _in_beta(rates.phidot)
    return Verdict(
        "(15)",
        _verdict(c),
        P.EQ15.shown(),
        shown_rows([phidot], [corrected]),
        "(15) inherits the nu_R of (14). With beta the bearing from the robot to the target "
        "(so that Delta = d (cos beta, sin beta)), printed - derived = "
        f"{_difference(c)}; with nu_R = V it holds ({at_top_speed.describe()}). "
        f"Counterexample {text}.",
        point,
        difference=_gap(c),
        summary=r"(15) inherits the $\nu_R$ of (14): it holds only at $V = \nu_R$.",
    )


def eq16() -> Verdict:
    """(16) phidot in (d, phi), with nu = V and Omega_T = w_t / d."""
    rates = D.polar_rates()
    printed = P.EQ16.rows[0].rhs
    c = compare(printed.subs({nu: V, Omega_T: w_t / d}), rates.phidot)
    return Verdict(
        "(16)",
        _verdict(c),
        P.EQ16.shown(),
        shown_rows([phidot], [rates.phidot]),
        "The chain rule through atan2 along (4) and (7), in (d, phi) (theta drops out), "
        f"gives phidot = {to_text(rates.robot_phidot)} + {to_text(rates.target_phidot)}, "
        "where w_t is the target velocity 90 deg CCW from the line of sight; the paper's "
        "Omega_T is w_t/d and |w_t|/d <= nu_T/d. With nu = V: "
        f"{c.describe()}. So (16) is right, including the sign of (nu/d) sin(phi) (a robot "
        "driving past a target on its left sees phi grow), though not by the route printed "
        "(relation '(15) -> (16)').",
        difference=_gap(c),
        summary=(
            r"The chain rule along (4) and (7) gives (16) with $\nu = V$ and $\Omega_T = w_t/d$, "
            "though not by the route printed."
        ),
    )


def eq17() -> Verdict:
    """(17) = (11)."""
    c = compare(sp.Matrix(P.EQ17.rhs()), sp.Matrix(P.EQ11.rhs()))
    return Verdict(
        "(17)",
        _verdict(c),
        P.EQ17.shown(),
        shown_rows(_lhs(P.EQ17), P.EQ11.rhs()),
        f"(17) restates (11) ({c.describe()}); the same wrap caveat applies to e_2.",
        difference=_gap(c),
        summary="(17) restates (11).",
    )


def sign_conventions(printed: sp.Expr, derived: sp.Expr) -> list[tuple[int, int]]:
    """The sign conventions ``(s_phi, s_Omega)`` under which ``printed`` is ``derived``.

    The printed symbols are read as ``phi' = s_phi phi`` and ``Omega' = s_Omega Omega``;
    ``derived`` (in the CCW quantities) is rewritten in them: ``phidot' = s_phi phidot``.
    """
    found = []
    for s_phi in (1, -1):
        for s_omega in (1, -1):
            rewritten = s_phi * derived.subs(
                {phi: s_phi * phi, Omega: s_omega * Omega}, simultaneous=True
            )
            if compare(printed, rewritten).equal:
                found.append((s_phi, s_omega))
    return found


def eq18() -> Verdict:
    """(18) the collected error dynamics: nu_R for V and two signs."""
    rates = D.polar_rates()
    disturbances = {nuhat_T: w_r, Omega_T: w_t / d}
    printed = sp.Matrix(P.EQ18.rhs()).subs(disturbances)
    derived = sp.Matrix([rates.ddot, rates.phidot])
    c = compare(printed, derived)
    c_top = compare(printed.subs(nu_R, V), derived)
    conventions = sign_conventions(
        P.EQ18.rows[1].rhs.subs({Omega_T: 0, nu_R: V}), rates.robot_phidot
    )
    point = {d: 2, phi: sp.pi / 6, V: 1, nu_R: 1, Omega: sp.Rational(1, 2), w_r: 0, w_t: 0}
    text, point = _counterexample(printed, derived, c, point)
    return Verdict(
        "(18)",
        _verdict(c),
        P.EQ18.shown(),
        shown_rows(_lhs(P.EQ18), [rates.ddot, rates.phidot]),
        "Both rows are wrong: row 1 has the maximum speed nu_R for the actual speed V (right "
        "only when V = nu_R), and row 2 disagrees with (16) twice, +Omega instead of -Omega "
        f"and -(nu_R/d) sin(phi) instead of +(V/d) sin(phi). printed - derived = "
        f"{_difference(c)}; even with "
        f"V = nu_R: {_difference(c_top)}. No sign convention repairs row 2: of the four "
        "readings phi -> +-phi, Omega -> +-Omega, "
        f"{'none makes it hold' if not conventions else f'these make it hold: {conventions}'}"
        " (the term (V/d) sin(phi) is odd in phi, so its sign relative to phidot is fixed "
        "by the kinematics; +Omega alone is right if Omega is the clockwise rate, as in the "
        f"printed (2)). Counterexample (top speed, still target) {text}.",
        point,
        difference=_gap(c),
        summary=(
            r"Row 1 has $\nu_R$ for $V$; row 2 has $+\Omega$ for $-\Omega$ and $-(\nu_R/d) \sin "
            r"\varphi$ for $+(V/d) \sin \varphi$, which no sign convention repairs."
        ),
    )


def eq19(table: Sequence[tuple[str, str, str]]) -> Verdict:
    """(19) the fuzzy law's sign, against Table 1 under (4) and (11)."""
    sign = pursuit_sign(table)
    verdict = {1: "convention", -1: "holds", 0: "fails"}[sign]
    derived = sign * k * phi if sign else sp.Function("F")(d, phi)
    return Verdict(
        "(19)",
        verdict,
        P.EQ19.shown() + Shown(r", \; k > 0", ", k > 0"),
        shown_rows([Omega_F], [derived]) + Shown(r", \; k \geq 0", ", k >= 0"),
        {
            1: "(19) with k > 0 has the opposite sign to Table 1 under (4) and (11). ",
            -1: "(19) has Table 1's sign under (4) and (11). ",
            0: "Table 1 gives Omega_F both signs relative to phi. ",
        }[sign]
        + "Table 1 (right-hand sets rb, r, rf -> steering vr, r) read with phi > 0 = target "
        "on the left (by (11): a target straight to the left has phi = pi/2) and Omega > 0 "
        "= left turn (by (4), theta CCW) gives sign(Omega_F) = "
        f"{'+' if sign > 0 else '-' if sign < 0 else 'mixed'} sign(phi). "
        + (
            "So (19) with k > 0 holds only if Omega is the clockwise rate, the convention of "
            "the printed (2) and of the +Omega in (18); under (4) and (11) the pursuit law "
            "is Omega_F = +k phi, and (19) as printed steers away from the target. "
            "Counterexample: a target to the right front, phi = -pi/4 (set rf), gets steering "
            "r (a right turn, Omega < 0) from Table 1, while (19) gives Omega_F = k pi/4 > 0 "
            "(a left turn)."
            if sign > 0
            else ""
        ),
        difference=_gap_rows([derived - P.EQ19.rows[0].rhs]) if sign else None,
        summary={
            1: r"Table 1 steers towards the target, $\Omega_F = +k \varphi$ with $k \geq 0$ "
            r"under (4) and (11): (19) holds only for a clockwise $\Omega$.",
            -1: "(19) has Table 1's sign under (4) and (11).",
            0: r"Table 1 gives $\Omega_F$ both signs relative to $\varphi$.",
        }[sign],
    )


# --- section 4 -------------------------------------------------------------------------


def eq20() -> Verdict:
    """(20) Euler forward discretisation of (4)."""
    step = D.euler_step()
    c = compare(sp.Matrix(P.EQ20.rhs()), step.first_order)
    return Verdict(
        "(20)",
        _verdict(c),
        P.EQ20.shown(),
        shown_rows(_lhs(P.EQ20), list(step.first_order)),
        "The exact step of (4) with V, Omega held over a period is "
        f"{to_text(list(step.exact))}; its first-order Taylor polynomial in T is (20) "
        f"({c.describe()}): (20) is Euler forward, as stated, with local error "
        f"{to_text(list(step.remainder))} T^2 + O(T^3).",
        difference=_gap(c),
        summary=(
            "(20) is the first-order Taylor polynomial in $T$ of the exact step: Euler forward, "
            "as stated."
        ),
    )


# --- relations used between equations ---------------------------------------------------


def rel_phi_range() -> Verdict:
    """phi in (-pi, pi] for the unwrapped (11)."""
    printed = P.EQ11.rows[1].rhs
    point = {x: 0, y: 0, x_T: -1, y_T: 1, theta: -sp.pi / 2}
    value = at(printed, point)
    wrapped = value - 2 * sp.pi * sp.ceiling((value - sp.pi) / (2 * sp.pi))
    inside = bool(-sp.pi < value <= sp.pi)
    return Verdict(
        P.REL_PHI_RANGE.key,
        "holds" if inside else "fails",
        P.REL_PHI_RANGE.shown(),
        Shown(
            r"\varphi = \operatorname{wrap}\left(\operatorname{atan2}(y_T - y, x_T - x) - "
            r"\theta\right), \; \operatorname{wrap}(a) = a - 2\pi \left\lceil \frac{a - \pi}"
            r"{2\pi} \right\rceil",
            "phi = wrap(atan2(y_T - y, x_T - x) - theta), "
            "wrap(a) = a - 2 pi ceil((a - pi)/(2 pi))",
        ),
        "atan2 lies in (-pi, pi] but theta does not stop it leaving the interval: at "
        f"{format_point(point)} (11) gives phi = {to_text(value)}. The claim needs the wrap "
        f"(which gives {to_text(wrapped)}), as docs/design.md does; the wrap shifts phi by a "
        "multiple of 2 pi, piecewise constant, so phidot is unchanged.",
        point,
        summary=(
            r"(11) as printed stays in $(-\pi, \pi]$."
            if inside
            else rf"(11) as printed leaves $(-\pi, \pi]$ (it gives $\varphi = {to_latex(value)}$ "
            "at a point): the claim needs the wrap."
        ),
        label=r"$\varphi \in (-\pi, \pi]$",
    )


def rel_nonintegrable() -> Verdict:
    """(6) is non-integrable: the Lie bracket condition."""
    det = D.lie_bracket_determinant()
    return Verdict(
        P.REL_NONINTEGRABLE.key,
        "holds" if det != 0 and det.is_number else "undecided",
        P.REL_NONINTEGRABLE.shown(),
        Shown(
            r"\det\left[g_1, g_2, [g_1, g_2]\right] = " + to_latex(det),
            f"det[g1, g2, [g1, g2]] = {to_text(det)}",
        ),
        "The input fields of (5), g1 = (cos theta, sin theta, 0) and g2 = (0, 0, 1), and "
        f"their Lie bracket span R^3 everywhere (determinant {to_text(det)}), so the "
        "distribution is not involutive and, by Frobenius, (6) is not integrable.",
        summary=(
            "$g_1$, $g_2$ and their Lie bracket span $R^3$ everywhere, so by Frobenius (6) is "
            "not integrable."
        ),
    )


def rel_nuhat_bound() -> Verdict:
    """|nuhat_T| <= nu_T."""
    norm = D.disturbance_norm()
    radial, _ = D.los_components()
    return Verdict(
        P.REL_NUHAT_BOUND.key,
        "holds" if norm == 0 else "undecided",
        P.REL_NUHAT_BOUND.shown(),
        shown_rows([sp.Abs(w_r)], [sp.sqrt(nu_x**2 + nu_y**2)], "<="),
        f"nuhat_T = w_r = {to_text(radial)} with psi the bearing; w_r^2 + w_t^2 - "
        f"(nu_x^2 + nu_y^2) simplifies to {to_text(norm)}, so |w_r| <= |rdot| <= nu_T.",
        summary=r"$w_r^2 + w_t^2 = \nu_x^2 + \nu_y^2$, so $|\hat{\nu}_T| = |w_r| \leq \nu_T$.",
        label=r"$|\hat{\nu}_T| \leq \nu_T$",
    )


def rel_delta_dot() -> Verdict:
    """Deltadot = nu_T (cos, sin) theta_T - nu_R (cos, sin) theta."""
    field = D.unicycle()
    derived = sp.Matrix([nu_x - field[0], nu_y - field[1]])
    target_speed = {nu_x: nu_T * sp.cos(theta_T), nu_y: nu_T * sp.sin(theta_T)}
    printed = sp.Matrix(P.REL_DELTA_DOT.rhs())
    c = compare(printed, derived.subs(target_speed))
    point = {theta: 0, theta_T: 0, V: sp.Rational(1, 2), nu_R: 1, nu_T: 0}
    text, point = _counterexample(printed, derived.subs(target_speed), c, point)
    return Verdict(
        P.REL_DELTA_DOT.key,
        _verdict(c),
        P.REL_DELTA_DOT.shown(),
        shown_rows(_lhs(P.REL_DELTA_DOT), list(derived)),
        "d/dt (x_T - x) = nu_x - V cos(theta) by (7) and (4): the robot's speed is V, not "
        f"its maximum nu_R; printed - derived = {_difference(c)}. Counterexample {text}.",
        point,
        difference=_gap(c),
        summary=r"The robot moves at its actual speed $V$, not at its maximum $\nu_R$.",
        label=r"$\dot{\Delta}$",
    )


def rel_delta_polar() -> Verdict:
    """Delta = d (cos beta, sin beta): which beta."""
    printed = sp.Matrix(P.REL_DELTA_POLAR.rhs())
    derived = sp.Matrix([Delta_x, Delta_y])
    cartesian = {Delta_x: x_T - x, Delta_y: y_T - y, d: P.EQ11.rows[0].rhs}
    readings = {
        "beta = atan2(y_T - y, x_T - x) (robot -> target)": sp.atan2(y_T - y, x_T - x),
        "beta = atan2(d_y, d_x), the atan2 form of (9) (target -> robot)": sp.atan2(
            y - y_T, x - x_T
        ),
        "beta = arctan|d_y/d_x|, (9) as printed": sp.atan(sp.Abs((y - y_T) / (x - x_T))),
    }
    results = {
        name: compare(printed.subs(beta, b_).subs(cartesian), derived.subs(cartesian))
        for name, b_ in readings.items()
    }
    holds = [name for name, c in results.items() if c.equal]
    first, oriented, _ = readings
    point = {x: 0, y: 0, x_T: 1, y_T: 0}  # target straight ahead along x
    beta9 = at(readings[oriented], point)
    printed_at = at(printed.subs(beta, beta9).subs(cartesian), point)
    return Verdict(
        P.REL_DELTA_POLAR.key,
        "convention" if holds == [first] else ("holds" if len(holds) == 3 else "fails"),
        P.REL_DELTA_POLAR.shown(),
        shown_rows([Delta_x, Delta_y], [d * sp.cos(psi), d * sp.sin(psi)])
        + Shown(
            r", \; \psi = \operatorname{atan2}(y_T - y, x_T - x)",
            ", psi = atan2(y_T - y, x_T - x)",
        ),
        "True only for "
        + "; ".join(f"{name} ({c.describe()})" for name, c in results.items() if c.equal)
        + ". It fails for "
        + "; ".join(f"{name}" for name, c in results.items() if not c.equal)
        + ": (9) defines beta from d_x = x - x_T, d_y = y - y_T, for which "
        "Delta = -d (cos beta, sin beta). The convention needed is the opposite of (9)'s. "
        f"Counterexample with (9)'s beta: at {format_point(point)}, beta = {to_text(beta9)} "
        f"and d (cos beta, sin beta) = {to_text(printed_at)}, while Delta = (1, 0).",
        point,
        summary=r"True only for $\beta$ pointing from the robot to the target, the opposite of "
        "(9)'s orientation.",
        label=r"$\Delta = d (\cos \beta, \sin \beta)$",
    )


def rel_14_to_15() -> Verdict:
    """(15) is (14) with Delta = d (cos beta, sin beta)."""
    c = compare(_in_beta(P.EQ14.rows[0].rhs), P.EQ15.rows[0].rhs)
    return Verdict(
        P.REL_14_TO_15.key,
        _verdict(c),
        P.REL_14_TO_15.shown(),
        P.EQ15.shown(),
        "The algebra of the step: printed (14) with Delta = d (cos beta, sin beta) is "
        f"printed (15) ({c.describe()}).",
        difference=_gap(c),
        summary=r"Printed (14) with $\Delta = d (\cos \beta, \sin \beta)$ is printed (15).",
        label=r"(14) $\to$ (15)",
    )


def rel_trig_identity() -> Verdict:
    """cos(beta) sin(theta) - sin(beta) cos(theta) = sin(theta - beta)."""
    row = P.REL_TRIG_IDENTITY.rows[0]
    c = compare(row.lhs, row.rhs)
    return Verdict(
        P.REL_TRIG_IDENTITY.key,
        _verdict(c),
        P.REL_TRIG_IDENTITY.shown(),
        P.REL_TRIG_IDENTITY.shown(),
        f"The sine subtraction formula ({c.describe()}).",
        difference=_gap(c),
        summary="The sine subtraction formula.",
        label=r"$\sin(\theta - \beta)$ identity",
    )


def rel_geometry() -> Verdict:
    """theta + phi - beta = pi: which beta, and its clash with Delta = d (cos, sin) beta."""
    row = P.REL_GEOMETRY.rows[0]
    phi_11 = P.EQ11.rows[1].rhs  # phi in the coordinates
    residual = row.lhs.subs(phi, phi_11) - row.rhs
    # equality modulo 2 pi: compare cos and sin of the residual with (1, 0)
    readings = {
        "beta = atan2(y_T - y, x_T - x) (robot -> target, as Delta = d (cos, sin) beta needs)": (
            sp.atan2(y_T - y, x_T - x)
        ),
        "beta = atan2(d_y, d_x) (target -> robot, the orientation of (9))": sp.atan2(
            y - y_T, x - x_T
        ),
    }
    results = {
        name: compare(
            sp.Matrix([sp.cos(residual), sp.sin(residual)]).subs(beta, b_), sp.Matrix([1, 0])
        )
        for name, b_ in readings.items()
    }
    (needed, oriented) = readings
    verdict = "convention" if results[oriented].equal and not results[needed].equal else "fails"
    both = sp.simplify(
        (d * sp.cos(beta)).subs(beta, theta + phi - sp.pi) + d * sp.cos(theta + phi)
    )
    point = {x: 0, y: 0, x_T: 1, y_T: 0, theta: 0}  # target straight ahead
    lhs_at = at(residual.subs(beta, readings[needed]) + row.rhs, point)
    return Verdict(
        P.REL_GEOMETRY.key,
        verdict,
        P.REL_GEOMETRY.shown(),
        Shown(
            r"\theta + \varphi - \psi \equiv 0 \pmod{2\pi}, \; \psi = "
            r"\operatorname{atan2}(y_T - y, x_T - x)",
            "theta + phi - psi = 0 (mod 2 pi), psi = atan2(y_T - y, x_T - x)",
        ),
        "True only for a beta pointing from the target to the robot, which contradicts the "
        "Delta = d (cos beta, sin beta) used with it. By (11), theta + phi is the bearing psi "
        "from the robot to the target (mod 2 pi), so theta + phi - beta = pi (mod 2 pi) "
        "holds for "
        + "; ".join(f"{n} ({c.describe()})" for n, c in results.items() if c.equal)
        + " and fails for "
        + "; ".join(n for n, c in results.items() if c.equal is False)
        + ". The paper uses it together with Delta = d (cos beta, sin beta), which needs "
        "the other beta: with beta = theta + phi - pi, d cos(beta) = -d cos(theta + phi) "
        f"(sum simplifies to {to_text(both)}), i.e. Delta = -Delta, so the two relations "
        "hold together only at d = 0. Counterexample with the robot -> target beta: at "
        f"{format_point(point)} (phi = 0, beta = 0), theta + phi - beta = {to_text(lhs_at)}, "
        "not pi.",
        point,
        summary=(
            r"True only for $\beta$ pointing from the target to the robot, which contradicts the "
            r"$\Delta = d (\cos \beta, \sin \beta)$ used with it."
        ),
        label=r"$\theta + \varphi - \beta = \pi$",
    )


def rel_15_to_16() -> Verdict:
    """Applying the identity and theta + phi - beta = pi to (15)."""
    robot_15 = P.EQ15.rows[0].rhs.subs({nu_T: 0, nu_R: nu})
    robot_16 = P.EQ16.rows[0].rhs.subs(Omega_T, 0)
    stated = sp.fu(robot_15.subs(beta, theta + phi - sp.pi))
    needed = sp.fu(robot_15.subs(beta, theta + phi))
    c_stated = compare(stated, robot_16)
    c_needed = compare(needed, robot_16)
    point = {d: 2, phi: sp.pi / 6, nu: 1, Omega: 0, theta: 0}
    route, target = at(stated, point), at(robot_16, point)
    return Verdict(
        P.REL_15_TO_16.key,
        _verdict(c_stated),
        Shown(
            r"\text{(15)} \xrightarrow{\theta + \varphi - \beta = \pi} "
            + to_latex(P.EQ16.rows[0].rhs),
            f"(15) with theta + phi - beta = pi gives {to_text(P.EQ16.rows[0].rhs)}",
        ),
        Shown(
            to_latex(phidot) + " = " + to_latex(stated) + r" \; (+\Omega_T)",
            f"phidot = {to_text(stated)} (+ Omega_T)",
        ),
        "Robot part of (15) (target terms aside, nu_R written nu): with beta = theta + phi "
        f"- pi it becomes {to_text(stated)}, not the {to_text(robot_16)} of (16) "
        f"(at {format_point(point)}: {to_text(route)} against {to_text(target)}). "
        f"With beta = theta + phi instead it gives (16) ({c_needed.describe()}). So (16) is "
        "right, but does not follow from the relation printed; the sign of the printed "
        "(18) is what that relation would give.",
        point,
        difference=_ZERO if c_stated.equal else _gap_rows(c_stated.difference),
        summary=(
            r"With $\beta = \theta + \varphi - \pi$ the robot's part of (15) gives $-(\nu/d) "
            r"\sin \varphi$, the opposite sign to (16); $\beta = \theta + \varphi$ gives (16)."
        ),
        label=r"(15) $\to$ (16)",
    )


def rel_omega_t_bound() -> Verdict:
    """|Omega_T| <= nu_T/d."""
    coeff = D.lateral_disturbance_bound()
    norm = D.disturbance_norm()
    ok = sp.simplify(coeff - 1 / d) == 0 and norm == 0
    return Verdict(
        P.REL_OMEGA_T_BOUND.key,
        "holds" if ok else "undecided",
        P.REL_OMEGA_T_BOUND.shown(),
        shown_rows([sp.Abs(w_t / d)], [nu_T / d], "<="),
        "The target's part of phidot is w_t/d, linear in the tangential velocity alone with "
        f"coefficient {to_text(coeff)}; |w_t| <= |rdot| <= nu_T (w_r^2 + w_t^2 = |rdot|^2).",
        summary=r"The target's part of $\dot{\varphi}$ is $w_t/d$, and $|w_t| \leq \nu_T$.",
        label=r"$|\Omega_T| \leq \nu_T/d$",
    )


def rel_18_collects() -> Verdict:
    """(18) collects (12) and (16)."""
    printed = sp.Matrix(P.EQ18.rhs())
    collected = sp.Matrix([P.EQ12.rows[0].rhs, P.EQ16.rows[0].rhs]).subs(nu, nu_R)
    c = compare(printed, collected)
    point = {d: 2, phi: sp.pi / 6, nu_R: 1, Omega: sp.Rational(1, 2), nuhat_T: 0, Omega_T: 0}
    text, point = _counterexample(printed, collected, c, point)
    return Verdict(
        P.REL_18_COLLECTS.key,
        _verdict(c),
        P.REL_18_COLLECTS.shown(),
        shown_rows(_lhs(P.EQ18), list(collected)),
        "With nu written nu_R, (18) - [(12), (16)] = "
        f"{_difference(c)}: row 1 agrees, row 2 has the robot's part of (16) with its sign "
        "reversed (+Omega - (nu_R/d) sin(phi)). (18) is not (12) and (16) collected: "
        f"{text.replace('derived', '[(12), (16)]')}.",
        point,
        difference=_gap(c),
        summary="Row 1 agrees; row 2 has the robot's part of (16) with its sign reversed.",
    )


# --- all of them ------------------------------------------------------------------------


@cache
def equations(table: tuple[tuple[str, str, str], ...]) -> tuple[Verdict, ...]:
    """Verdicts on (1)-(20), in order.

    Parameters
    ----------
    table : tuple of (str, str, str)
        Table 1's rows (:data:`fuzzytrack.controller.paper.TABLE_1`), needed by (19).

    Returns
    -------
    tuple of Verdict
        One per equation.
    """
    return (
        eq1(), eq2(), eq3(), eq4(), eq5(), eq6(), eq7(), eq8(), eq9(), eq10(),
        eq11(), eq12(), eq13(), eq14(), eq15(), eq16(), eq17(), eq18(), eq19(table), eq20(),
    )  # fmt: skip


@cache
def relations() -> tuple[Verdict, ...]:
    """Verdicts on the relations the text uses, in the paper's order.

    Returns
    -------
    tuple of Verdict
        One per relation.
    """
    return (
        rel_phi_range(),
        rel_nonintegrable(),
        rel_nuhat_bound(),
        rel_delta_dot(),
        rel_delta_polar(),
        rel_14_to_15(),
        rel_trig_identity(),
        rel_geometry(),
        rel_15_to_16(),
        rel_omega_t_bound(),
        rel_18_collects(),
    )
