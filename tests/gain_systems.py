"""Test data of the gain checks: the paper's controller with its far-front rules changed.

In the paper's rule base the rules (far, rf), (far, f) and (far, lf) all conclude ``z``,
so ``Omega_F = 0`` for ``d >= 3.5 m`` and ``|phi| <= 45 deg`` (the dead zone, ``k = 0``).
:func:`far_front_repair` makes (far, rf) and (far, lf) conclude other steering terms.
"""

from __future__ import annotations

import dataclasses

from fuzzytrack.controller.config import Config, default_config


def far_front_repair(config: Config | None = None, right: str = "vr", left: str = "vl") -> Config:
    """``config`` (default: the paper's) with (far, rf) -> ``right``, (far, lf) -> ``left``."""
    config = default_config() if config is None else config
    d, phi = config.fis.inputs
    out = config.fis.outputs[0]
    rules = list(config.fis.rules)
    for angle, steer in (("rf", right), ("lf", left)):
        key = (d.term_index("far") + 1, phi.term_index(angle) + 1)
        i = next(i for i, r in enumerate(rules) if r.antecedent == key)
        rules[i] = dataclasses.replace(rules[i], consequent=(out.term_index(steer) + 1,))
    fis = dataclasses.replace(config.fis, rules=tuple(rules))
    return Config(dataclasses.replace(config.controller, fis=fis), f"far-front {right}/{left}")
