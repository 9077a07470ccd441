"""The symbols of the paper and of the derivation, defined once.

Every module of :mod:`proofs` takes its symbols from here, so that the paper's
transcription (:mod:`fuzzytrack.proofs.printed`) and the first-principles derivation
(:mod:`fuzzytrack.proofs.derive`) speak about the same objects.  Names follow the paper;
units are SI (m, s, rad) and the sign conventions are those of docs/design.md:
theta counter-clockwise (CCW) from the x axis, ``phi > 0`` when the target is
on the robot's left, ``Omega > 0`` turning left.

Two clashes in the paper's notation are resolved here:

* the paper calls both the robot's linear speed and the Lyapunov candidate
  ``V``.  Here ``V`` is always the speed [m/s]; the paper's Lyapunov candidate
  is ``V_L`` and the corrected one is ``W``;
* the paper's error dynamics use an undefined ``nu`` ((12), (13), (16)) and the
  maximum speed ``nu_R`` ((14), (15), (18)) where the kinematics (4) have the
  actual speed ``V``.  Both are kept as separate symbols, so each verdict can
  say which identification it needs.
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.latex import LatexPrinter
from sympy.printing.str import StrPrinter

__all__ = [
    "V_F",
    "V_L",
    "K_omega",
    "L",
    "Omega",
    "Omega_F",
    "Omega_T",
    "Omega_max",
    "T",
    "V",
    "Vdot_L",
    "b",
    "beta",
    "d",
    "d_s",
    "dtheta_F",
    "ell",
    "gamma_F",
    "k",
    "k_min",
    "lam",
    "nu",
    "nu_R",
    "nu_T",
    "nuhat_T",
    "omega_F",
    "phi",
    "psi",
    "r_w",
    "t",
    "theta_T",
    "to_latex",
    "to_text",
    "w_r",
    "w_t",
]

# --- time ---------------------------------------------------------------------------
t = sp.Symbol("t", real=True)  #: time [s]
T = sp.Symbol("T", positive=True)  #: sampling period of (20) [s]

# --- robot configuration and inputs (4) --------------------------------------------
x, y, theta = sp.symbols("x y theta", real=True)  #: robot position [m], heading [rad]
V = sp.Symbol("V", real=True)  #: the robot's actual linear speed (4) [m/s]
Omega = sp.Symbol("Omega", real=True)  #: turn rate theta-dot (4) [rad/s], CCW positive
xdot, ydot, thetadot = sp.symbols("xdot ydot thetadot", real=True)  #: rates of (4)

# --- wheels (1)-(2) -----------------------------------------------------------------
Omega_L, Omega_R = sp.symbols("Omega_L Omega_R", real=True)  #: wheel speeds [rad/s]
r_w = sp.Symbol("r_w", positive=True)  #: wheel radius [m]
ell = sp.Symbol("l", positive=True)  #: track width l [m]

# --- target (7) ---------------------------------------------------------------------
x_T, y_T = sp.symbols("x_T y_T", real=True)  #: target position [m]
nu_x, nu_y = sp.symbols("nu_x nu_y", real=True)  #: target velocity components [m/s]
theta_T = sp.Symbol("theta_T", real=True)  #: target heading [rad], used in (14)
nu_T = sp.Symbol("nu_T", positive=True)  #: bound on the target's speed (7) [m/s]
nu_R = sp.Symbol("nu_R", positive=True)  #: the robot's maximum speed V_max [m/s]

# --- relative geometry (8)-(11) -----------------------------------------------------
d = sp.Symbol("d", positive=True)  #: distance robot -> target (8), (11) [m]
phi = sp.Symbol("phi", real=True)  #: line-of-sight angle (11) [rad]
psi = sp.Symbol("psi", real=True)  #: absolute LOS bearing atan2(y_T - y, x_T - x) [rad]
beta = sp.Symbol("beta", real=True)  #: the paper's bearing angle (9) [rad]
Delta_x, Delta_y = sp.symbols("Delta_x Delta_y", real=True)  #: x_T - x, y_T - y [m]
d_x, d_y = sp.symbols("d_x d_y", real=True)  #: x - x_T, y - y_T as in (9) [m]
ddot, phidot = sp.symbols("ddot phidot", real=True)  #: d-dot [m/s], phi-dot [rad/s]

# --- target velocity in the line-of-sight frame (derived) --------------------------
w_r = sp.Symbol("w_r", real=True)  #: radial component, along robot -> target [m/s]
w_t = sp.Symbol("w_t", real=True)  #: tangential component, 90 deg CCW from LOS [m/s]

# --- the paper's disturbance symbols (12), (16) and its undefined speed ------------
nu = sp.Symbol("nu", real=True)  #: the speed written "nu" in (12), (13), (16) [m/s]
nuhat_T = sp.Symbol("nuhat_T", real=True)  #: radial target velocity of (12) [m/s]
Omega_T = sp.Symbol("Omega_T", real=True)  #: lateral disturbance of (16) [rad/s]

# --- control law and proof (19), Theorem 1 -------------------------------------------
Omega_F = sp.Symbol("Omega_F", real=True)  #: fuzzy angular velocity (19) [rad/s]
k = sp.Symbol("k", positive=True)  #: the gain k(d, phi) at the point considered [1/s]
k_min = sp.Symbol("k_min", positive=True)  #: the proof's lower bound on k [1/s]
lam = sp.Symbol("lambda", positive=True)  #: Lyapunov weight lambda [1/m] (paper), [1/m^2]
c_1, c_2 = sp.symbols("c_1 c_2", positive=True)  #: constants of the final bound
V_L = sp.Symbol("V_L", real=True)  #: the paper's Lyapunov candidate V(d, phi)
Vdot_L = sp.Symbol("Vdot_L", real=True)  #: its derivative

# --- corrected statement -------------------------------------------------------------
d_s = sp.Symbol("d_s", positive=True)  #: safe distance [m]
b = sp.Symbol("b", positive=True)  #: velocity band of V = nu_R sat((d - d_s)/b) [m]
Omega_max = sp.Symbol("Omega_max", positive=True)  #: bound on |Omega_F| [rad/s]

# --- the user's controller: laws of a wired fuzzy system ----------------------------
K_omega = sp.Symbol("K_omega", positive=True)  #: steering gain of Omega = K_omega dtheta [1/s]
L = sp.Symbol("L", positive=True)  #: a bicycle's wheelbase [m]
#: Undefined functions of ``(d, phi)``: the fuzzy system's outputs, in SI, left general.
dtheta_F = sp.Function("Delta_theta_F", real=True)  #: heading correction [rad] (the paper's)
omega_F = sp.Function("Omega_F", real=True)  #: turn-rate command [rad/s]
gamma_F = sp.Function("gamma_F", real=True)  #: front-wheel angle [rad], |gamma_F| < pi/2
V_F = sp.Function("V_F", real=True)  #: fuzzy forward speed [m/s]

# --- discrete time (20) --------------------------------------------------------------
x_k, y_k, theta_k = sp.symbols("x_k y_k theta_k", real=True)  #: state at step k
x_k1, y_k1, theta_k1 = sp.symbols("x_k+1 y_k+1 theta_k+1", real=True)  #: at step k+1
V_k, Omega_k = sp.symbols("V_k Omega_k", real=True)  #: inputs held over step k


class _Latex(LatexPrinter):
    """sympy's LaTeX printer with the paper's spellings (atan2, varphi)."""

    def _print_atan2(self, expr: sp.atan2, exp: str | None = None) -> str:
        y_, x_ = (self._print(arg) for arg in expr.args)
        return rf"\operatorname{{atan2}}\left({y_}, {x_}\right)"

    def _print_Function(self, expr: sp.Function, exp: str | None = None) -> str:
        if expr.func.__name__ == "atan2":
            return self._print_atan2(expr)
        if expr.func.__name__ == "phi":  # phi(t)
            args = ", ".join(self._print(arg) for arg in expr.args)
            return rf"\varphi\left({args}\right)"
        return super()._print_Function(expr, exp)


def to_latex(expr: sp.Basic) -> str:
    """LaTeX of ``expr`` as the paper writes it (``\\varphi``, ``\\operatorname{atan2}``).

    Parameters
    ----------
    expr : sympy.Basic
        The expression.

    Returns
    -------
    str
        Its LaTeX.
    """
    names = {phi: r"\varphi", phidot: r"\dot{\varphi}"}
    return _Latex({"symbol_names": names}).doprint(expr)


class _Text(StrPrinter):
    """sympy's plain-text printer, one line: matrices as ``[a; b]``, intervals as ``(a, b]``."""

    def _print_MatrixBase(self, expr: sp.MatrixBase) -> str:
        rows = (
            "[" + ", ".join(self._print(e) for e in expr.row(i)) + "]" for i in range(expr.rows)
        )
        return "[" + ", ".join(rows) + "]" if expr.cols > 1 else self._column(expr)

    def _column(self, expr: sp.MatrixBase) -> str:
        return "[" + "; ".join(self._print(e) for e in expr) + "]"

    _print_MutableDenseMatrix = _print_MatrixBase
    _print_ImmutableDenseMatrix = _print_MatrixBase

    def _print_Interval(self, expr: sp.Interval) -> str:
        left = "(" if expr.left_open else "["
        right = ")" if expr.right_open else "]"
        return f"{left}{self._print(expr.start)}, {self._print(expr.end)}{right}"


def to_text(expr: sp.Basic) -> str:
    """``expr`` in sympy's plain-text notation on one line.

    Parameters
    ----------
    expr : sympy.Basic
        An expression, matrix or interval.

    Returns
    -------
    str
        One line, e.g. ``[a; b]`` for a column.
    """
    return _Text().doprint(expr)
