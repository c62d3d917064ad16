"""Every environment id of trailer_gym, registered in one place (idempotent; run on import).

Entry points are strings and the step limits literals, so registering imports no env module
(the env modules' ``EPISODE_STEPS`` must equal these: tests/test_envs.py checks it).
"""

from __future__ import annotations

import gymnasium as gym

TRAILER_EPISODE_STEPS = 800  # 40 s at 20 Hz (trailer_gym.envs.trailer_task.EPISODE_STEPS)
SUITCASE_EPISODE_STEPS = 400  # 20 s at 20 Hz (trailer_gym.envs.suitcase_task.EPISODE_STEPS)


def _entry(module: str, cls: str, steps: int) -> dict:
    return dict(entry_point=f"trailer_gym.envs.{module}:{cls}Env",
                vector_entry_point=f"trailer_gym.envs.{module}:{cls}VectorEnv", max_episode_steps=steps)


ENVS = {
    "trailer_gym/TrailerSpeed-v0": _entry("trailer", "TrailerSpeed", TRAILER_EPISODE_STEPS),
    "trailer_gym/TrailerHitchDamper-v0": _entry("trailer", "TrailerHitchDamper", TRAILER_EPISODE_STEPS),
    "trailer_gym/SuitcaseSpeed-v0": _entry("suitcase", "SuitcaseSpeed", SUITCASE_EPISODE_STEPS),
    # the realistic variants: unknown vehicle per episode, noisy sensors only, a lagged actuator
    "trailer_gym/TrailerSpeedRealistic-v0": _entry("trailer", "TrailerSpeedRealistic", TRAILER_EPISODE_STEPS),
    "trailer_gym/TrailerHitchDamperRealistic-v0": _entry("trailer", "TrailerHitchDamperRealistic",
                                                         TRAILER_EPISODE_STEPS),
    "trailer_gym/SuitcaseSpeedRealistic-v0": _entry("suitcase", "SuitcaseSpeedRealistic", SUITCASE_EPISODE_STEPS),
}


def register_envs() -> None:
    for env_id, kwargs in ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, **kwargs)
