"""What a region certificate guarantees a run: its least distance and its entry time.

For the corrected candidate ``W = phi^2/2 + lambda (d - d_s)^2/2`` a certificate (of the
continuous-time dynamics (12), (16), :func:`fuzzytrack.analysis.regions.certify.certify`,
or of the sampled-data loop (20),
:func:`fuzzytrack.analysis.regions.sampled_data.certify_sampled`) proves levels
``b* < c*`` for every target motion of speed at most ``nu_T`` (the candidate's
disturbance model).  Two consequences follow.

**Least distance** (:func:`minimum_distance`, :func:`distance_guarantee`).  On
``{W <= c}``, ``lambda (d - d_s)^2 / 2 = c - phi^2 / 2 <= c``, with equality only at
``phi = 0``, so the least ``d`` of the set is ``d_s - sqrt(2 c / lambda)``.  The set
``{W <= c}`` is forward invariant for ``u <= c < c*`` where ``u`` is the ultimate level
(``b*`` in continuous time, ``m = max(b*, c_bar)`` for the sampled loop): at a point of
the annulus ``{u < W < c*}`` ``W`` decreases, and from ``{W <= b*}`` the sampled loop
jumps at most to ``c_bar``.  A run that starts in ``{W <= c}`` therefore keeps
``d >= d_s - sqrt(2 max(c, u) / lambda)`` for all time (at the sampling instants for the
loop (20)), and ``d >= d_s - sqrt(2 u / lambda)`` once it has entered the ultimate bound.
For ``c = c*`` (a supremum) the bound holds for every start with ``W < c*``.  A bound
``<= 0`` claims nothing (the set reaches ``d = 0``): it is reported as ``0`` and
``collision_free`` is False.

**Entry time** (:func:`entry_bound`).  The certificate's ``b*`` and ``c*`` come from the
levels of the boxes not proven (:func:`fuzzytrack.analysis.regions.levels.level_gap`):
none of them meets ``(b*, c*)``, and the boxes tile the domain minus the excluded
neighbourhood (where ``W <= b*``), which contains ``{W <= c}``.  So every point of the
annulus ``{b* < W <= W0}``, ``W0 < c*``, lies in a proven box meeting it, whose
enclosure bounds the decrease there: ``dW/dt <= -epsilon`` with ``-epsilon`` the largest
upper bound over those boxes (continuous time), ``Delta W <= -delta`` per period (the
loop (20)).  A run from ``W(0) = W0`` stays in ``{W <= W0}`` and while ``W > b*``,
``W(t) <= W0 - epsilon t``: it enters ``{W <= b*}`` by ``T_enter = (W0 - b*) / epsilon``,
or after at most ``ceil((W0 - b*) / delta)`` periods.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import PROVEN, Certificate
from fuzzytrack.analysis.regions.sampled_data import SampledCertificate
from fuzzytrack.controller.errors import ConfigError

__all__ = [
    "DistanceGuarantee",
    "EntryBound",
    "distance_guarantee",
    "entry_bound",
    "least_decrease",
    "minimum_distance",
]


@dataclass(frozen=True)
class DistanceGuarantee:
    """The least robot-target distance a certificate guarantees (:func:`distance_guarantee`).

    Attributes
    ----------
    level : float
        ``c``: the runs start in ``{W <= c}`` (``W < c*`` when ``c = c*``) [-].
    ultimate_level : float
        ``b*`` (continuous time) or ``max(b*, c_bar)`` (sampled loop) [-].
    transient : float
        ``d >= transient`` for all time [m]; 0 if no collision freedom is claimed.
    ultimate : float
        ``d >= ultimate`` after entering ``{W <= ultimate_level}`` [m]; 0 if nothing is
        claimed.
    """

    level: float
    ultimate_level: float
    transient: float
    ultimate: float

    @property
    def collision_free(self) -> bool:
        """True if every run from ``{W <= level}`` keeps ``d > 0``."""
        return self.transient > 0.0

    @property
    def ultimately_collision_free(self) -> bool:
        """True if ``d > 0`` is guaranteed once a run is in the ultimate bound."""
        return self.ultimate > 0.0


@dataclass(frozen=True)
class EntryBound:
    """A certified bound on the time to enter ``{W <= b*}`` (:func:`entry_bound`).

    Attributes
    ----------
    start_level : float
        ``W0 = W(d0, phi0)`` of the start [-].
    ultimate_bound : float
        ``b*`` [-].
    rate : float or None
        ``epsilon`` [1/s] (continuous time) or ``delta`` [-] per period (sampled loop);
        None if the start is already in ``{W <= b*}``.
    time : float
        ``T_enter`` [s]: the run is in ``{W <= b*}`` at (or, in continuous time, before)
        this time.
    periods : int or None
        Periods of the sampled loop (``time = periods T``); None in continuous time.
    """

    start_level: float
    ultimate_bound: float
    rate: float | None
    time: float
    periods: int | None


def _corrected(candidate: Candidate) -> Candidate:
    if candidate.name != "corrected":
        raise ConfigError(
            f"candidate: the distance guarantee needs the corrected candidate (its W is "
            f"quadratic in d - d_s), not {candidate.name!r}"
        )
    return candidate


def _level(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise ConfigError(f"{name}: a level of W must be finite and >= 0, got {value!r}")
    return value


def minimum_distance(candidate: Candidate, level: float) -> float:
    """The least ``d`` on ``{W <= level}`` of the corrected candidate, or 0.

    Parameters
    ----------
    candidate : Candidate
        The corrected candidate (``lambda`` [1/m^2], ``params.d_s`` [m]).
    level : float
        ``c >= 0`` [-].

    Returns
    -------
    float
        ``max(0, d_s - sqrt(2 c / lambda))`` [m], reached at ``phi = 0``.

    Raises
    ------
    ConfigError
        Another candidate, a negative or non-finite ``level``.
    """
    candidate = _corrected(candidate)
    level = _level("level", level)
    return max(0.0, candidate.params.d_s - math.sqrt(2.0 * level / candidate.lam))


def _certificate(cert: Certificate | SampledCertificate) -> Certificate:
    return cert.certificate if isinstance(cert, SampledCertificate) else cert


def _levels(cert: Certificate | SampledCertificate) -> tuple[float, float, float]:
    """``(b*, ultimate level, c*)`` of an existing certificate."""
    exists = cert.exists if isinstance(cert, SampledCertificate) else cert.levels.exists
    if not exists:
        raise ConfigError("certificate: it proves no region (no annulus of decrease)")
    levels = _certificate(cert).levels
    top = cert.ultimate_bound if isinstance(cert, SampledCertificate) else levels.ultimate_bound
    return levels.ultimate_bound, top, levels.roa_level


def _start(name: str, value: float, roa: float, *, closed: bool) -> float:
    value = _level(name, value)
    if value > roa or (value == roa and not closed):
        raise ConfigError(
            f"{name}: {value!r} is outside the certified region (c* = {roa!r}, a supremum)"
        )
    return value


def distance_guarantee(
    cert: Certificate | SampledCertificate, level: float | None = None
) -> DistanceGuarantee:
    """The least distance of every run from ``{W <= level}`` (module docstring).

    Parameters
    ----------
    cert : Certificate or SampledCertificate
        A certificate of the corrected candidate that proves a region.
    level : float, optional
        ``c`` with ``0 <= c <= c*`` [-]; default ``c*`` (every start with ``W < c*``).

    Returns
    -------
    DistanceGuarantee
        For the sampled loop the distances hold at the sampling instants.

    Raises
    ------
    ConfigError
        No region, another candidate, ``level`` negative or above ``c*``.
    """
    candidate = _corrected(_certificate(cert).candidate)
    _, top, roa = _levels(cert)
    c = roa if level is None else _start("level", level, roa, closed=True)
    return DistanceGuarantee(
        c, top, minimum_distance(candidate, max(c, top)), minimum_distance(candidate, top)
    )


def least_decrease(
    cert: Certificate | SampledCertificate, upper: float, lower: float | None = None
) -> float:
    """``epsilon`` (or ``delta``): the least decrease over the proven boxes meeting levels.

    Parameters
    ----------
    cert : Certificate or SampledCertificate
        A certificate that proves a region.
    upper : float
        ``c`` with ``b* < c < c*`` [-].
    lower : float, optional
        ``a`` with ``b* <= a < c`` [-]; default ``b*``: the levels are the annulus.

    Returns
    -------
    float
        ``-max vdot.hi`` over the proven boxes whose ``W`` range meets ``[a, c]``: a bound
        ``dW/dt <= -epsilon`` [1/s] (continuous) or ``Delta W <= -delta`` [-] per period
        (sampled loop) on ``{a < W <= c}``; ``> 0``.

    Raises
    ------
    ConfigError
        No region, ``upper`` not in ``(b*, c*)``, ``lower`` not in ``[b*, upper)``.
    """
    b, _, roa = _levels(cert)
    c = _start("upper", upper, roa, closed=False)
    a = b if lower is None else _level("lower", lower)
    if not b <= a < c:
        raise ConfigError(f"lower, upper: need b* = {b!r} <= {a!r} < {c!r}")
    inner = _certificate(cert)
    meets = (inner.value.hi >= a) & (inner.value.lo <= c) & inner.mask(PROVEN)
    return float(-np.max(inner.vdot.hi[meets]))


def entry_bound(
    cert: Certificate | SampledCertificate, start_level: float, bins: int = 1
) -> EntryBound:
    """The certified time to enter ``{W <= b*}`` from ``W(0) = start_level``.

    With ``bins = 1`` the bound of the module docstring; with more, ``[b*, W0]`` is cut
    into ``bins`` equal bins of width ``h`` with their own least decrease
    ``epsilon_k`` (:func:`least_decrease`): ``W`` decreases, so a run spends at most
    ``h / epsilon_k`` [s] (``ceil(h / delta_k)`` periods: its values there drop by
    ``delta_k`` each) with ``W`` in bin ``k``, and the sum bounds the entry time.  The
    rate near ``b*`` (where the decrease vanishes) then no longer sets the whole bound.

    Parameters
    ----------
    cert : Certificate or SampledCertificate
        A certificate that proves a region.
    start_level : float
        ``W0 = W(d0, phi0)`` of the start (``candidate.value(d0, phi0)``), ``0 <= W0 <
        c*`` [-].
    bins : int
        Number of level bins, >= 1.

    Returns
    -------
    EntryBound
        ``sum_k h / epsilon_k`` [s] in continuous time (``(W0 - b*) / epsilon`` for one
        bin); ``sum_k ceil(h / delta_k)`` periods of ``T`` for the sampled loop; 0 if
        ``W0 <= b*``.  ``rate`` is the least decrease over the whole annulus
        ``[b*, W0]``.

    Raises
    ------
    ConfigError
        No region, ``start_level`` negative, not finite or not below ``c*``, ``bins < 1``.
    """
    if isinstance(bins, bool) or not isinstance(bins, int) or bins < 1:
        raise ConfigError(f"bins: the number of level bins must be an integer >= 1, got {bins!r}")
    b, _, roa = _levels(cert)
    w0 = _start("start_level", start_level, roa, closed=False)
    sampled = isinstance(cert, SampledCertificate)
    if w0 <= b:
        return EntryBound(w0, b, None, 0.0, 0 if sampled else None)
    edges = np.linspace(b, w0, bins + 1)
    edges[0], edges[-1] = b, w0
    rates = np.array([least_decrease(cert, hi, lo) for lo, hi in pairwise(edges)])
    widths = np.diff(edges)
    rate = least_decrease(cert, w0)
    if sampled:
        periods = int(np.ceil(widths / rates).sum())
        return EntryBound(w0, b, rate, periods * cert.T, periods)
    return EntryBound(w0, b, rate, float((widths / rates).sum()), None)
