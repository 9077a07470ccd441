"""Remark 3's approximation error: the fuzzy law against a reference law with a constant gain.

Remark 3 of the paper bounds the tracking error by ``O(epsilon)`` when the fuzzy law
approximates the reference law ``Omega* = -k phi`` (the paper's sign; ``+k phi`` under the
convention of docs/design.md, see :mod:`fuzzytrack.analysis.surface.gain`) with a
uniformly bounded error ``epsilon``, ``k`` a *constant* gain.  So

    ``epsilon(k) = max over the domain of |Omega_F(d, phi) - k phi|``   [rad/s]

and the smallest such bound is ``epsilon* = min over k of epsilon(k)``.  On a sampled
surface ``epsilon(k)`` is the upper envelope of the ``2 N`` lines
``+-(omega_i - k phi_i)``, a convex piecewise-linear function of ``k``:
:func:`minimax_gain` finds its minimum exactly (no tolerance) from that envelope.
The paper states no value of ``k``, so there is no "epsilon at the paper's k" to add.

This is not the residual of a smooth model ``k_fit(d, phi) phi`` of the law (the
"spline fit error" of :mod:`fuzzytrack.analysis.surface.gain`): that model has a
varying gain and can follow the surface closely, while Remark 3's reference law cannot.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from fuzzytrack.analysis.surface.sampling import Surface
from fuzzytrack.controller.errors import InputError
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "PAPER_K",
    "Remark3",
    "approximation_error",
    "minimax_gain",
    "remark3_error",
]

Array = NDArray[np.float64]

#: The constant gain ``k`` [1/s] the paper states for its reference law: none.
PAPER_K: float | None = None


def _as_pairs(phi: ArrayLike, omega: ArrayLike) -> tuple[Array, Array]:
    """``phi`` and ``omega`` as flat float arrays of one size, finite, at least one."""
    p = np.asarray(phi, dtype=float).ravel()
    w = np.asarray(omega, dtype=float).ravel()
    if p.size != w.size:
        raise InputError(f"phi ({p.size} values) and omega ({w.size} values) differ in size")
    if p.size == 0:
        raise InputError("phi and omega are empty: no approximation error to compute")
    if not (np.isfinite(p).all() and np.isfinite(w).all()):
        raise InputError("phi and omega must be finite (drop the nodes where no rule fires)")
    return p, w


def approximation_error(phi: ArrayLike, omega: ArrayLike, k: float) -> float:
    """``max |omega - k phi|``: the distance of the law from ``Omega* = k phi`` [rad/s].

    Parameters
    ----------
    phi : array_like
        Line-of-sight angles [rad].
    omega : array_like, same size
        ``Omega_F`` at those points [rad/s].
    k : float
        The reference law's constant gain [1/s].

    Returns
    -------
    float
        The largest deviation [rad/s].

    Raises
    ------
    InputError
        Arrays of different sizes, empty, or not finite.
    """
    p, w = _as_pairs(phi, omega)
    return float(np.max(np.abs(w - k * p)))


def _envelope(slopes: Array, intercepts: Array) -> tuple[Array, Array]:
    """The lines of the upper envelope of ``y = m k + c``, by increasing slope.

    One line per slope (the highest), then the convex-hull trick: a line is dropped
    when its neighbours meet at or above it.
    """
    order = np.lexsort((intercepts, slopes))
    m, c = slopes[order], intercepts[order]
    last = np.append(m[1:] != m[:-1], True)  # the highest intercept of each slope
    m, c = m[last], c[last]
    hull: list[int] = []
    for i in range(m.size):
        while len(hull) >= 2:
            a, b = hull[-2], hull[-1]
            # b is useless if the crossing of a and i lies at or left of that of a and b.
            if (c[i] - c[a]) * (m[b] - m[a]) >= (c[b] - c[a]) * (m[i] - m[a]):
                hull.pop()
            else:
                break
        hull.append(i)
    return m[hull], c[hull]


def minimax_gain(phi: ArrayLike, omega: ArrayLike) -> tuple[float, float]:
    """The constant gain closest to the law in the max norm, and that distance (exact).

    Minimises ``epsilon(k) = max_i |omega_i - k phi_i|`` over ``k``: the upper envelope
    of the lines ``+-(omega_i - k phi_i)`` is built exactly and its lowest point is where
    the last line of negative slope meets the first of positive slope (or a flat piece,
    whose midpoint is returned).

    Parameters
    ----------
    phi : array_like
        Line-of-sight angles [rad], at least one non-zero.
    omega : array_like, same size
        ``Omega_F`` there [rad/s].

    Returns
    -------
    k : float
        The minimising gain [1/s].
    epsilon : float
        ``epsilon(k)`` [rad/s], the smallest over every constant gain.

    Raises
    ------
    InputError
        Arrays of different sizes, empty, not finite, or every ``phi`` zero (then no
        ``k`` is singled out).
    """
    p, w = _as_pairs(phi, omega)
    if not (p != 0).any():
        raise InputError("every phi is 0: the gain k of Omega* = k phi is not determined")
    m, c = _envelope(np.concatenate([-p, p]), np.concatenate([w, -w]))
    first_up = int(np.searchsorted(m, 0.0, side="right"))
    last_down = first_up - 1
    if m[last_down] == 0.0:  # a flat piece: every k between its ends is optimal
        left = (c[last_down] - c[last_down - 1]) / (m[last_down - 1] - m[last_down])
        right = (c[first_up] - c[last_down]) / (m[last_down] - m[first_up])
        k = 0.5 * (left + right)
    else:
        k = (c[first_up] - c[last_down]) / (m[last_down] - m[first_up])
    return float(k), approximation_error(p, w, float(k))


@dataclass(frozen=True)
class Remark3:
    """Remark 3's epsilon on a sampled surface.

    Attributes
    ----------
    k_best : float
        The constant gain minimising the error [1/s].
    epsilon : float
        ``max |Omega_F - k_best phi|`` over the defined nodes [rad/s].
    at : tuple of float
        ``(d, phi)`` [m, rad] of a node where ``epsilon`` is reached.
    n_nodes : int
        Nodes used (those where a rule fires).
    domain : dict
        ``{"d": [lo, hi], "phi": [lo, hi]}`` [m, rad] of the grid.
    grid : tuple of int
        ``(n_d, n_phi)``.
    paper_k : float or None
        :data:`PAPER_K`; ``epsilon_at_paper_k`` is None when it is.
    epsilon_at_paper_k : float or None
        [rad/s]
    """

    k_best: float
    epsilon: float
    at: tuple[float, float]
    n_nodes: int
    domain: dict[str, list[float]]
    grid: tuple[int, int]
    paper_k: float | None
    epsilon_at_paper_k: float | None

    def as_dict(self) -> dict[str, Any]:
        """The ``remark3`` block of the gain check's document (JSON-ready).

        Returns
        -------
        dict
            The attributes, plus ``reference_law`` and ``note`` in words.
        """
        return {
            "reference_law": "Omega* = k phi with a constant k [1/s] (Remark 3; the paper "
            "writes -k phi under its sign convention)",
            "k_best": self.k_best,
            "epsilon": self.epsilon,
            "epsilon_at": list(self.at),
            "n_nodes": self.n_nodes,
            "domain": self.domain,
            "grid": list(self.grid),
            "paper_k": self.paper_k,
            "epsilon_at_paper_k": self.epsilon_at_paper_k,
            "note": "epsilon(k) = max |Omega_F - k phi| over the sampled surface, minimised "
            "exactly over k; the paper states no value of k",
        }


def remark3_error(surface: Surface, paper_k: float | None = PAPER_K) -> Remark3:
    """Remark 3's epsilon of the sampled law: the best constant gain and its error.

    Parameters
    ----------
    surface : Surface
        ``Omega_F`` [rad/s] on the grid; nodes where no rule fires are left out.
    paper_k : float or None
        The paper's gain [1/s], if it states one.

    Returns
    -------
    Remark3

    Raises
    ------
    InputError
        No node with a defined ``Omega_F`` and ``phi != 0``.
    """
    D, P = surface.mesh()
    ok = np.isfinite(surface.omega)
    d, phi, omega = D[ok], P[ok], surface.omega[ok]
    k, eps = minimax_gain(phi, omega)
    worst = int(np.argmax(np.abs(omega - k * phi)))
    return Remark3(
        k_best=k,
        epsilon=eps,
        at=(float(d[worst]), float(phi[worst])),
        n_nodes=int(ok.sum()),
        domain={
            "d": [float(surface.d[0]), float(surface.d[-1])],
            "phi": [float(surface.phi[0]), float(surface.phi[-1])],
        },
        grid=(int(surface.d.size), int(surface.phi.size)),
        paper_k=paper_k,
        epsilon_at_paper_k=None if paper_k is None else approximation_error(phi, omega, paper_k),
    )
