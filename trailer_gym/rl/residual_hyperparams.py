"""The residual hyperparameters' names and their check, without Stable-Baselines3: ``config`` reads
the names to tell them from the algorithm's keyword arguments, ``residual`` applies the settings.
What each one means: the ``trailer_gym.rl.residual`` docstring.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from trailer_gym.rl.baselines import BASELINE_NAMES, is_baseline

DEFAULT_SCALE = 1.0
MAX_SCALE = 2.0  # the action range's width: a larger correction only clips


class ResidualSettings(NamedTuple):
    base: str  # the baseline's name
    scale: float  # the correction's range [action units]
    shield: bool = False  # keep the baseline's braking
    observe: bool = False  # the agent also sees the baseline's action and memory
    until_latch: bool = False  # no correction once the baseline has latched
    from_rocked: bool = False  # no correction before the suitcase rule has felt the bump

    def switches(self) -> dict[str, bool]:
        """The booleans by name, for ResidualAction's and ResidualVecEnv's keyword-only arguments."""
        return {name: getattr(self, name) for name in SWITCHES}


SWITCHES = ResidualSettings._fields[2:]  # its booleans, after base and scale
FLAGS = tuple(f"residual_{name}" for name in SWITCHES)  # their hyperparameters
KEYS = ("residual", "residual_scale") + FLAGS  # every residual hyperparameter (not rl-zoo3 keys)


def residual_settings(hp: dict[str, Any]) -> ResidualSettings | None:
    """The residual's settings from the hyperparameters, None without ``residual``; bad values are errors."""
    name = hp.get("residual")
    if name is None:
        for key in ("residual_scale",) + FLAGS:
            if key in hp:
                raise ValueError(f"hyperparameter {key} is given without residual (the baseline it corrects)")
        return None
    if not isinstance(name, str) or not is_baseline(name):
        raise ValueError(f"hyperparameter residual: must be a baseline name ({', '.join(sorted(BASELINE_NAMES))} "
                         f"or constant:<c1 N s/m>), got {name!r}")
    scale = hp.get("residual_scale", DEFAULT_SCALE)
    try:
        scale = float(scale)
    except (TypeError, ValueError):
        scale = math.nan
    if not (0.0 < scale <= MAX_SCALE):  # NaN fails too
        raise ValueError(f"hyperparameter residual_scale: must be in (0, {MAX_SCALE:g}] (action units), "
                         f"got {hp.get('residual_scale')!r}")
    flags = {key: hp.get(key, False) for key in FLAGS}
    for key, value in flags.items():
        if not isinstance(value, bool):  # YAML's true/false; a string "false" would be truthy
            raise ValueError(f"hyperparameter {key}: must be true or false, got {value!r}")
    return ResidualSettings(name, scale, **{key.removeprefix("residual_"): value for key, value in flags.items()})
