"""The paper's equations (1)-(20), its relations and its proof, exactly as printed.

Each item is a :class:`Printed`: the equation number (or the name of a relation
used in the text), the rows transcribed as sympy expressions *with the paper's
typos and signs*, the paper's own LaTeX copied verbatim (``source``), and where
it is printed.  Nothing here is corrected; :mod:`fuzzytrack.proofs.verdicts` compares these
transcriptions with :mod:`fuzzytrack.proofs.derive`.

Notation (see :mod:`fuzzytrack.proofs.symbols`): the paper's Lyapunov candidate
``V(d, phi)`` is ``V_L`` here, because ``V`` is the robot's speed; the paper's
undefined ``nu`` and its maximum speed ``nu_R`` are kept as printed.  Time
derivatives are plain symbols (``xdot``, ``ddot``, ``phidot``), since a printed
equation is a statement about their values at one instant.

Reading guide: ``EQ12`` is equation (12); ``REL_GEOMETRY`` is the relation
``theta + phi - beta = pi`` stated before (16); ``PROOF_VDOT`` is the derivative
written in the proof of Theorem 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp
from fuzzytrack.proofs.symbols import (
    V_L,
    Delta_x,
    Delta_y,
    Omega,
    Omega_F,
    Omega_k,
    Omega_L,
    Omega_R,
    Omega_T,
    T,
    V,
    V_k,
    Vdot_L,
    beta,
    c_1,
    c_2,
    d,
    d_x,
    d_y,
    ddot,
    ell,
    k,
    k_min,
    lam,
    nu,
    nu_R,
    nu_T,
    nu_x,
    nu_y,
    nuhat_T,
    phi,
    phidot,
    r_w,
    theta,
    theta_k,
    theta_k1,
    theta_T,
    thetadot,
    to_latex,
    to_text,
    x,
    x_k,
    x_k1,
    x_T,
    xdot,
    y,
    y_k,
    y_k1,
    y_T,
    ydot,
)

__all__ = [
    "ATAN2_PIECEWISE",
    "EQ1",
    "EQ2",
    "EQ3",
    "EQ4",
    "EQ5",
    "EQ6",
    "EQ7",
    "EQ8",
    "EQ9",
    "EQ10",
    "EQ11",
    "EQ12",
    "EQ13",
    "EQ14",
    "EQ15",
    "EQ16",
    "EQ17",
    "EQ18",
    "EQ19",
    "EQ20",
    "EQUATIONS",
    "PROOF_BOUND",
    "PROOF_CANDIDATE",
    "PROOF_CHOICE",
    "PROOF_FINAL",
    "PROOF_INEQ_COS",
    "PROOF_INEQ_NUHAT",
    "PROOF_INEQ_OMEGA_T",
    "PROOF_INEQ_SIN",
    "PROOF_LASALLE",
    "PROOF_VDOT",
    "PROOF_VDOT_CHAIN",
    "REL_14_TO_15",
    "REL_15_TO_16",
    "REL_18_COLLECTS",
    "REL_DELTA_DOT",
    "REL_DELTA_POLAR",
    "REL_GEOMETRY",
    "REL_NONINTEGRABLE",
    "REL_NUHAT_BOUND",
    "REL_OMEGA_T_BOUND",
    "REL_PHI_RANGE",
    "REL_TRIG_IDENTITY",
    "THEOREM1_CLAIM",
    "Printed",
    "Row",
    "Shown",
    "shown_rows",
]

#: Relation symbols a row may use, with their LaTeX.
RELATIONS = {"=": "=", "<=": r"\leq", ">=": r"\geq", "in": r"\in"}


@dataclass(frozen=True)
class Shown:
    """A formula for display: LaTeX (Markdown, JSON) and plain text (terminal).

    ``a + b`` concatenates both forms.

    Attributes
    ----------
    latex : str
        The LaTeX form.
    text : str
        The plain-text form, on one line.
    """

    latex: str
    text: str

    def __add__(self, other: Shown) -> Shown:
        return Shown(self.latex + other.latex, self.text + other.text)


@dataclass(frozen=True)
class Row:
    """One printed row ``lhs rel rhs``.

    Parameters
    ----------
    lhs, rhs : sympy.Basic
        The two sides as transcribed.
    rel : {"=", "<=", ">=", "in"}
        The relation between them.
    """

    lhs: sp.Basic
    rel: str
    rhs: sp.Basic

    def text(self) -> str:
        """The row in sympy's plain-text notation."""
        return f"{to_text(self.lhs)} {self.rel} {to_text(self.rhs)}"

    def latex(self, align: bool = False) -> str:
        """The row in LaTeX, ``lhs \\rel rhs`` (``lhs &\\rel rhs`` if ``align``)."""
        amp = "&" if align else ""
        return f"{to_latex(self.lhs)} {amp}{RELATIONS[self.rel]} {to_latex(self.rhs)}"


@dataclass(frozen=True)
class Printed:
    """An equation, relation or proof line of the paper, as printed.

    Parameters
    ----------
    key : str
        ``"(12)"`` for a numbered equation, otherwise a short name.
    rows : tuple of Row
        The transcription; empty for a claim made only in words.
    source : str
        The paper's LaTeX (or words), copied verbatim.
    where : str
        Where the paper prints it.
    """

    key: str
    rows: tuple[Row, ...]
    source: str
    where: str

    def latex(self) -> str:
        """The transcription in LaTeX (rows stacked with ``aligned``)."""
        if not self.rows:
            return r"\text{" + self.source + "}"
        if len(self.rows) == 1:
            return self.rows[0].latex()
        body = r" \\ ".join(row.latex(align=True) for row in self.rows)
        return r"\begin{aligned} " + body + r" \end{aligned}"

    def text(self) -> str:
        """The transcription in plain text (rows separated by ``;``)."""
        return "; ".join(row.text() for row in self.rows) if self.rows else self.source

    def shown(self) -> Shown:
        """Both display forms."""
        return Shown(self.latex(), self.text())

    def rhs(self) -> tuple[sp.Basic, ...]:
        """The right-hand sides of the rows."""
        return tuple(row.rhs for row in self.rows)


def shown_rows(lhs: Sequence[sp.Basic], rhs: Sequence[sp.Basic], rel: str = "=") -> Shown:
    """Display rows ``lhs[i] rel rhs[i]`` (stacked with ``aligned`` if more than one).

    Parameters
    ----------
    lhs, rhs : sequence of sympy.Basic
        Left and right sides, one per row (of one length).
    rel : {"=", "<=", ">=", "in"}, optional
        The relation of every row.

    Returns
    -------
    Shown
        The rows in LaTeX and in text.
    """
    rows = [Row(a, rel, c) for a, c in zip(lhs, rhs, strict=True)]
    return Printed("", tuple(rows), "", "").shown()


def _sym(name: str) -> sp.Symbol:
    """A display-only real symbol (a left-hand side the paper names)."""
    return sp.Symbol(name, real=True)


# --- Section 2.1: kinematics ------------------------------------------------------

EQ1 = Printed(
    "(1)",
    (Row(V, "=", r_w / 2 * (Omega_L + Omega_R)),),
    r"V(t) = \frac{r_w}{2} (\Omega_L(t) + \Omega_R(t))",
    "section 2.1",
)

EQ2 = Printed(
    "(2)",
    (Row(Omega, "=", r_w / ell * (Omega_L - Omega_R)),),
    r"\Omega(t) = \frac{r_w}{l} (\Omega_L(t) - \Omega_R(t))",
    "section 2.1",
)

EQ3 = Printed(
    "(3)",
    (Row(_sym("Xdot"), "=", sp.Function("f")(_sym("X"), V, Omega)),),
    r"\dot{X}(t) = f(X(t), V(t), \Omega(t))",
    "section 2.1",
)

EQ4 = Printed(
    "(4)",
    (
        Row(xdot, "=", V * sp.cos(theta)),
        Row(ydot, "=", V * sp.sin(theta)),
        Row(thetadot, "=", Omega),
    ),
    r"\dot{x}(t) = V(t) \cos \theta(t), \dot{y}(t) = V(t) \sin \theta(t), "
    r"\dot{\theta}(t) = \Omega(t)",
    "section 2.1",
)

EQ5 = Printed(
    "(5)",
    (
        Row(
            sp.Matrix([xdot, ydot, thetadot]),
            "=",
            sp.MatMul(
                sp.Matrix([[sp.cos(theta), 0], [sp.sin(theta), 0], [0, 1]]), sp.Matrix([V, Omega])
            ),
        ),
    ),
    r"\dot{q} = \begin{bmatrix} \dot{x} \\ \dot{y} \\ \dot{\theta} \end{bmatrix} = "
    r"\begin{bmatrix} \cos \theta & 0 \\ \sin \theta & 0 \\ 0 & 1 \end{bmatrix} "
    r"\begin{bmatrix} V \\ \Omega \end{bmatrix}",
    "section 2.1",
)

EQ6 = Printed(
    "(6)",
    (
        Row(
            sp.MatMul(sp.Matrix([[-sp.sin(theta), sp.cos(theta)]]), sp.Matrix([xdot, ydot])),
            "=",
            sp.Integer(0),
        ),
    ),
    r"\begin{bmatrix} -\sin \theta & \cos \theta \end{bmatrix} "
    r"\begin{bmatrix} \dot{x} \\ \dot{y} \end{bmatrix} = 0",
    "section 2.1",
)

# --- Section 2.2: target and geometry ---------------------------------------------

EQ7 = Printed(
    "(7)",
    (
        Row(sp.Tuple(_sym("r_x"), _sym("r_y")), "=", sp.Tuple(x_T, y_T)),
        Row(sp.sqrt(nu_x**2 + nu_y**2), "<=", nu_T),
    ),
    r"r(t) = (r_x(t), r_y(t)) = (x_T, y_T), \|\dot{r}(t)\| \leq \nu_T",
    "section 2.2 (the text names the components of the target velocity nu_x, nu_y)",
)

EQ8 = Printed(
    "(8)",
    (Row(d, "=", sp.sqrt((x - x_T) ** 2 + (y - y_T) ** 2)),),
    r"d = \sqrt{(x - x_T)^2 + (y - y_T)^2}",
    "section 2.2",
)

EQ9 = Printed(
    "(9)",
    (
        Row(d_x, "=", x - x_T),
        Row(d_y, "=", y - y_T),
        Row(beta, "=", sp.atan(sp.Abs(d_y / d_x))),
    ),
    r"\beta = \tan^{-1} \left| \frac{d_y}{d_x} \right| "
    r"(with d_x = x - x_T and d_y = y - y_T, 'the absolute bearing angle from the robot "
    r"to the target')",
    "section 2.2",
)

#: The paper's four-quadrant arctangent (10), in its own arguments (y, x).
ATAN2_PIECEWISE = sp.Piecewise(
    (sp.atan(y / x), x > 0),
    (sp.atan(y / x) + sp.pi, (y >= 0) & (x < 0)),
    (sp.atan(y / x) - sp.pi, (y < 0) & (x < 0)),
    (sp.pi / 2, (y > 0) & sp.Eq(x, 0)),
    (-sp.pi / 2, (y < 0) & sp.Eq(x, 0)),
    (sp.nan, True),
)

EQ10 = Printed(
    "(10)",
    (Row(sp.Function("atan2")(y, x), "=", ATAN2_PIECEWISE),),
    r"\text{atan2}(y, x) = \arctan(y/x) [x > 0]; \arctan(y/x) + \pi [y \geq 0, x < 0]; "
    r"\arctan(y/x) - \pi [y < 0, x < 0]; +\pi/2 [y > 0, x = 0]; -\pi/2 [y < 0, x = 0]; "
    r"\text{undefined} [y = 0, x = 0]",
    "section 2.2",
)

EQ11 = Printed(
    "(11)",
    (
        Row(d, "=", sp.sqrt((x_T - x) ** 2 + (y_T - y) ** 2)),
        Row(phi, "=", sp.atan2(y_T - y, x_T - x) - theta),
    ),
    r"d(t) = \|r(t) - X(t)\|, \varphi(t) = \text{atan2}(r_y - X_y, r_x - X_x) - \theta",
    "section 3 (r = (x_T, y_T), X = (x, y, theta))",
)

# --- Section 3.1: error dynamics --------------------------------------------------

EQ12 = Printed(
    "(12)",
    (Row(ddot, "=", -nu * sp.cos(phi) + nuhat_T),),
    r"\dot{d} = -\nu \cos \varphi + \hat{\nu}_T(t)",
    "section 3.1",
)

EQ13 = Printed(
    "(13)",
    (Row(ddot, "<=", -nu * sp.cos(phi) + nu_T),),
    r"\dot{d} \leq -\nu \cos \varphi + \nu_T",
    "section 3.1",
)

EQ14 = Printed(
    "(14)",
    (
        Row(
            phidot,
            "=",
            (
                Delta_x * (nu_T * sp.sin(theta_T) - nu_R * sp.sin(theta))
                - Delta_y * (nu_T * sp.cos(theta_T) - nu_R * sp.cos(theta))
            )
            / (Delta_x**2 + Delta_y**2)
            - Omega,
        ),
    ),
    r"\dot{\varphi} = \frac{\Delta_x(\nu_T \sin \theta_T - \nu_R \sin \theta) - "
    r"\Delta_y(\nu_T \cos \theta_T - \nu_R \cos \theta)}{\Delta_x^2 + \Delta_y^2} - \Omega",
    "section 3.1",
)

EQ15 = Printed(
    "(15)",
    (
        Row(
            phidot,
            "=",
            (
                d * sp.cos(beta) * (nu_T * sp.sin(theta_T) - nu_R * sp.sin(theta))
                - d * sp.sin(beta) * (nu_T * sp.cos(theta_T) - nu_R * sp.cos(theta))
            )
            / d**2
            - Omega,
        ),
    ),
    r"\dot{\varphi} = \frac{d \cos \beta(\nu_T \sin \theta_T - \nu_R \sin \theta) - "
    r"d \sin \beta(\nu_T \cos \theta_T - \nu_R \cos \theta)}{d^2} - \Omega",
    "section 3.1",
)

EQ16 = Printed(
    "(16)",
    (Row(phidot, "=", nu / d * sp.sin(phi) - Omega + Omega_T),),
    r"\dot{\varphi} = \frac{\nu}{d} \sin \varphi - \Omega + \Omega_T(t)",
    "section 3.1",
)

EQ17 = Printed(
    "(17)",
    (
        Row(_sym("e_1"), "=", sp.sqrt((x_T - x) ** 2 + (y_T - y) ** 2)),
        Row(_sym("e_2"), "=", sp.atan2(y_T - y, x_T - x) - theta),
    ),
    r"e_1 = d = \|r - X\| = \sqrt{(x_T - x)^2 + (y_T - y)^2}, "
    r"e_2 = \varphi = \text{atan2}((y_T - y), (x_T - x)) - \theta",
    "section 3.1",
)

EQ18 = Printed(
    "(18)",
    (
        Row(ddot, "=", -nu_R * sp.cos(phi) + nuhat_T),
        Row(phidot, "=", Omega - nu_R / d * sp.sin(phi) + Omega_T),
    ),
    r"\dot{e}_1 = \dot{d} = -\nu_R \cos \varphi + \hat{\nu}_T(t), "
    r"\dot{e}_2 = \dot{\varphi} = \Omega - \frac{\nu_R}{d} \sin \varphi + \Omega_T(t)",
    "section 3.1",
)

# --- Section 3.2: control law ------------------------------------------------------

EQ19 = Printed(
    "(19)",
    (Row(Omega_F, "=", -k * phi),),
    r"\Omega_F = -k(d, \varphi) \varphi, k(d, \varphi) > 0",
    "section 3.2 (k is the value of k(d, phi) at the point considered)",
)

# --- Section 4: discrete-time simulation ---------------------------------------------

EQ20 = Printed(
    "(20)",
    (
        Row(x_k1, "=", x_k + V_k * sp.cos(theta_k) * T),
        Row(y_k1, "=", y_k + V_k * sp.sin(theta_k) * T),
        Row(theta_k1, "=", theta_k + Omega_k * T),
    ),
    r"x(k+1) = x(k) + V(k) \cos \theta(kT) \cdot T, "
    r"y(k+1) = y(k) + V(k) \sin \theta(kT) \cdot T, "
    r"\theta(k+1) = \theta(k) + \Omega(k) \cdot T",
    "section 4",
)

#: The numbered equations in order.
EQUATIONS: tuple[Printed, ...] = (
    EQ1, EQ2, EQ3, EQ4, EQ5, EQ6, EQ7, EQ8, EQ9, EQ10,
    EQ11, EQ12, EQ13, EQ14, EQ15, EQ16, EQ17, EQ18, EQ19, EQ20,
)  # fmt: skip

# --- Relations the text uses between equations --------------------------------------

REL_PHI_RANGE = Printed(
    "phi in (-pi, pi]",
    (Row(phi, "in", sp.Interval.Lopen(-sp.pi, sp.pi)),),
    r"the line-of-sight angle \varphi ... always satisfies \varphi \in (-\pi, \pi]",
    "after (10) and after (11)",
)

REL_NONINTEGRABLE = Printed(
    "(6) is non-integrable",
    (),
    "Equation (6) is non-integrable and constitutes the nonholonomic constraint",
    "after (6)",
)

REL_NUHAT_BOUND = Printed(
    "|nuhat_T| <= nu_T",
    (Row(sp.Abs(nuhat_T), "<=", nu_T),),
    r"\hat{\nu}_T(t) is the projection of the target velocity onto the robot-target line, "
    r"satisfying |\hat{\nu}_T(t)| \leq \nu_T",
    "after (12)",
)

REL_DELTA_DOT = Printed(
    "Delta-dot",
    (
        Row(_sym("Deltadot_x"), "=", nu_T * sp.cos(theta_T) - nu_R * sp.cos(theta)),
        Row(_sym("Deltadot_y"), "=", nu_T * sp.sin(theta_T) - nu_R * sp.sin(theta)),
    ),
    r"\dot{\Delta}_x = \nu_T \cos \theta_T - \nu_R \cos \theta and the analogous "
    r"expression for \dot{\Delta}_y",
    "before (14) (the second row is the 'analogous expression')",
)

REL_DELTA_POLAR = Printed(
    "Delta = d (cos beta, sin beta)",
    (Row(Delta_x, "=", d * sp.cos(beta)), Row(Delta_y, "=", d * sp.sin(beta))),
    r"From Figure 2, \Delta_x = d \cos \beta and \Delta_y = d \sin \beta",
    "before (15)",
)

REL_14_TO_15 = Printed(
    "(14) -> (15)",
    (),
    "Substituting [Delta_x = d cos beta, Delta_y = d sin beta] into (14) gives (15)",
    "before (15)",
)

REL_TRIG_IDENTITY = Printed(
    "sin(theta - beta) identity",
    (
        Row(
            sp.cos(beta) * sp.sin(theta) - sp.sin(beta) * sp.cos(theta),
            "=",
            sp.sin(theta - beta),
        ),
    ),
    r"\cos \beta \sin \theta - \sin \beta \cos \theta = \sin(\theta - \beta)",
    "before (16)",
)

REL_GEOMETRY = Printed(
    "theta + phi - beta = pi",
    (Row(theta + phi - beta, "=", sp.pi),),
    r"the geometric relation \theta + \varphi - \beta = \pi (see Figure 2)",
    "before (16)",
)

REL_15_TO_16 = Printed(
    "(15) -> (16)",
    (),
    "Applying the identity and the geometric relation, equation (15) simplifies to (16)",
    "before (16)",
)

REL_OMEGA_T_BOUND = Printed(
    "|Omega_T| <= nu_T/d",
    (Row(sp.Abs(Omega_T), "<=", nu_T / d),),
    r"\Omega_T(t) captures the effect of the target's lateral motion on the LOS angle and "
    r"satisfies |\Omega_T(t)| \leq \nu_T/d",
    "after (16)",
)

REL_18_COLLECTS = Printed(
    "(18) collects (12) and (16)",
    (),
    "Collecting (12) and (16) ... the full error dynamics for d > 0 are (18)",
    "before (17)",
)

# --- Theorem 1 and its proof ---------------------------------------------------------

THEOREM1_CLAIM = Printed(
    "Theorem 1",
    (
        Row(sp.Limit(sp.Function("d")(sp.Symbol("t")), sp.Symbol("t"), sp.oo), "=", 0),
        Row(sp.Limit(sp.Function("phi")(sp.Symbol("t")), sp.Symbol("t"), sp.oo), "=", 0),
    ),
    r"If \nu_R > \nu_T, the closed-loop system is asymptotically stable and "
    r"\lim_{t \rightarrow \infty} d(t) = 0, \lim_{t \rightarrow \infty} \varphi(t) = 0",
    "section 3.2, Theorem 1",
)

PROOF_CANDIDATE = Printed(
    "Lyapunov candidate",
    (Row(V_L, "=", phi**2 / 2 + lam * d),),
    r"V(d, \varphi) = \frac{1}{2} \varphi^2 + \lambda d, \lambda > 0",
    "proof of Theorem 1",
)

PROOF_VDOT_CHAIN = Printed(
    "V-dot chain rule",
    (Row(Vdot_L, "=", phi * phidot + lam * ddot),),
    r"\dot{V} = \varphi \dot{\varphi} + \lambda \dot{d}",
    "proof of Theorem 1",
)

PROOF_VDOT = Printed(
    "V-dot",
    (
        Row(
            Vdot_L,
            "=",
            nu_R / d * phi * sp.sin(phi)
            - k * phi**2
            + phi * Omega_T
            - lam * nu_R * sp.cos(phi)
            + lam * nuhat_T,
        ),
    ),
    r"\dot{V} = \frac{\nu_R}{d} \varphi \sin \varphi - k(d, \varphi) \varphi^2 + "
    r"\varphi \Omega_T - \lambda \nu_R \cos \varphi + \lambda \hat{\nu}_T",
    "proof of Theorem 1 ('Substituting (18) and (19)')",
)

PROOF_INEQ_COS = Printed(
    "cos(phi) >= 1 - phi^2/2",
    (Row(sp.cos(phi), ">=", 1 - phi**2 / 2),),
    r"\cos \varphi \geq 1 - \frac{\varphi^2}{2} (for |\varphi| < \pi/2)",
    "proof of Theorem 1",
)

PROOF_INEQ_SIN = Printed(
    "phi sin(phi) <= phi^2",
    (Row(phi * sp.sin(phi), "<=", phi**2),),
    r"\varphi \sin \varphi \leq \varphi^2 (for |\varphi| < \pi/2)",
    "proof of Theorem 1",
)

PROOF_INEQ_OMEGA_T = Printed(
    "|phi Omega_T| <= nu_T/d |phi|",
    (Row(sp.Abs(phi * Omega_T), "<=", nu_T / d * sp.Abs(phi)),),
    r"|\varphi \Omega_T| \leq \frac{\nu_T}{d} |\varphi|",
    "proof of Theorem 1",
)

PROOF_INEQ_NUHAT = Printed(
    "|lambda nuhat_T| <= lambda nu_T",
    (Row(sp.Abs(lam * nuhat_T), "<=", lam * nu_T),),
    r"|\lambda \hat{\nu}_T| \leq \lambda \nu_T",
    "proof of Theorem 1",
)

PROOF_BOUND = Printed(
    "V-dot bound",
    (
        Row(
            Vdot_L,
            "<=",
            (nu_R / d - k_min + lam * nu_R / 2) * phi**2
            + nu_T / d * sp.Abs(phi)
            - lam * (nu_R - nu_T),
        ),
    ),
    r"\dot{V} \leq \left(\frac{\nu_R}{d} - k_{\min} + \frac{\lambda \nu_R}{2} \right) "
    r"\varphi^2 + \frac{\nu_T}{d} |\varphi| - \lambda(\nu_R - \nu_T)",
    "proof of Theorem 1 ('Applying these inequalities')",
)

PROOF_CHOICE = Printed(
    "choice of lambda and k_min",
    (),
    "Choosing lambda and k_min sufficiently large so that the coefficient of phi^2 is "
    "negative and lambda(nu_R - nu_T) dominates the linear term in |phi|",
    "proof of Theorem 1",
)

PROOF_FINAL = Printed(
    "final bound",
    (Row(Vdot_L, "<=", -c_1 * phi**2 - c_2),),
    r"\dot{V} \leq -c_1 \varphi^2 - c_2, c_1, c_2 > 0",
    "proof of Theorem 1",
)

PROOF_LASALLE = Printed(
    "LaSalle",
    (),
    "Since V-dot is not globally negative definite (it does not depend on d alone), we "
    "invoke LaSalle's Invariance Principle. The largest invariant set contained in "
    "{V-dot = 0} is {(d, phi) = (0, 0)}, and hence the system is asymptotically stable.",
    "proof of Theorem 1",
)
