"""One name per kind of evidence: how each finding of the report was established.

Every section, finding and table of the report names its evidence through
:func:`tier_text`, so a tier reads the same everywhere.
"""

from __future__ import annotations

__all__ = ["TIER_MEANINGS", "tier_text"]

#: What each tier of evidence means, in a few words.
TIER_MEANINGS = {
    "derived": "symbolic, exact",
    "certified": "interval branch and bound: a proof",
    "optimised": "local numerical search: evidence, not proof",
    "sampled": "a grid: evidence, not proof",
    "simulated": "closed-loop runs: evidence, not proof",
    "linearised": "at the rest point only",
}


def tier_text(tier: str, meaning: bool = True) -> str:
    """A tier as report text: ``**certified** (interval branch and bound: a proof)``.

    Parameters
    ----------
    tier : str
        One of :data:`TIER_MEANINGS`.
    meaning : bool
        Add what the tier means, in parentheses.

    Returns
    -------
    str
        Inline document text.

    Raises
    ------
    KeyError
        For a tier not in :data:`TIER_MEANINGS` (a programming error).
    """
    return f"**{tier}** ({TIER_MEANINGS[tier]})" if meaning else f"**{tier}**"
