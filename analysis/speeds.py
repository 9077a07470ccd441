"""One policy for a target at least as fast as the robot (``nu_T >= nu_R``).

Theorem 1 assumes ``nu_T < nu_R``: the robot can outrun the target.  Whether
the controller still tracks a faster target is a legitimate question, so every
command accepts ``nu_T >= nu_R``.  Each one then warns once, in the one line of
:func:`speed_warning`, records :data:`FLAG` (``true``) in its JSON, and every
analysis whose statement needs ``nu_T < nu_R`` says that it does not apply,
with :func:`reason`, instead of raising or claiming a result:

* the proof's gain bound (:func:`fuzzytrack.analysis.surface.gain_bounds.paper_condition`): no
  ``k_min`` makes the bound negative, ``k_min(d) = +inf``;
* the corrected condition and its annulus (:mod:`fuzzytrack.analysis.surface.gain_bounds`): at
  ``phi = 0`` the worst-case ``dW/dt`` is ``>= 0`` at every distance;
* the region and the tracking band (:mod:`fuzzytrack.analysis.regions.tiers`): no annulus of
  decrease exists.

Simulations, the control surface, ``k(d, phi)``, the V-dot maps and the local
analysis do not need the hypothesis and run as usual.
"""

from __future__ import annotations

#: The JSON key, ``true`` when ``nu_T >= nu_R``.
FLAG = "nu_T_ge_nu_R"

#: The policy in one sentence, for ``--help``.
HELP = (
    "nu_T >= nu_R (a target at least as fast as the robot) is accepted: the command "
    "warns once on stderr, records nu_T_ge_nu_R: true in its JSON, and every result "
    "that needs Theorem 1's hypothesis nu_T < nu_R says that it does not apply."
)


def target_not_slower(nu_R: float, nu_T: float) -> bool:
    """Whether ``nu_T >= nu_R``, so that Theorem 1's hypothesis ``nu_T < nu_R`` fails.

    Parameters
    ----------
    nu_R, nu_T : float
        The robot's maximum speed and the bound on the target's speed [m/s].
    """
    return not nu_T < nu_R


def reason(nu_R: float, nu_T: float) -> str:
    """Why an analysis that needs ``nu_T < nu_R`` does not apply.

    Parameters
    ----------
    nu_R, nu_T : float
        Speeds [m/s], ``nu_T >= nu_R``.
    """
    return (
        f"does not apply: nu_T = {nu_T:g} m/s >= nu_R = {nu_R:g} m/s, and Theorem 1 assumes "
        "nu_T < nu_R (a target at least as fast as the robot can keep it from closing the "
        "distance, so no gain bound, annulus of decrease or tracking band exists)"
    )


def speed_warning(nu_R: float, nu_T: float, consequence: str) -> str | None:
    """The one-line warning a command prints when ``nu_T >= nu_R``, else None.

    Parameters
    ----------
    nu_R, nu_T : float
        Speeds [m/s].
    consequence : str
        What the command does about it, e.g. ``"simulating anyway"``.

    Returns
    -------
    str or None
        ``"warning: nu_T = X m/s >= nu_R = Y m/s: Theorem 1 assumes nu_T < nu_R;
        <consequence>"``, or None when ``nu_T < nu_R``.
    """
    if not target_not_slower(nu_R, nu_T):
        return None
    return (
        f"warning: nu_T = {nu_T:g} m/s >= nu_R = {nu_R:g} m/s: Theorem 1 assumes "
        f"nu_T < nu_R; {consequence}"
    )
