"""Every environment id of trailer_gym, registered in one place (idempotent; run on import)."""

from __future__ import annotations

import gymnasium as gym

from trailer_gym.envs.suitcase import EPISODE_STEPS as SUITCASE_EPISODE_STEPS
from trailer_gym.envs.trailer_task import EPISODE_STEPS

ENVS = {
    "trailer_gym/TrailerSpeed-v0": dict(
        entry_point="trailer_gym.envs.trailer:TrailerSpeedEnv",
        vector_entry_point="trailer_gym.envs.trailer:TrailerSpeedVectorEnv",
        max_episode_steps=EPISODE_STEPS),
    "trailer_gym/TrailerHitchDamper-v0": dict(
        entry_point="trailer_gym.envs.trailer:TrailerHitchDamperEnv",
        vector_entry_point="trailer_gym.envs.trailer:TrailerHitchDamperVectorEnv",
        max_episode_steps=EPISODE_STEPS),
    "trailer_gym/SuitcaseSpeed-v0": dict(
        entry_point="trailer_gym.envs.suitcase:SuitcaseSpeedEnv",
        vector_entry_point="trailer_gym.envs.suitcase:SuitcaseSpeedVectorEnv",
        max_episode_steps=SUITCASE_EPISODE_STEPS),
}


def register_envs() -> None:
    for env_id, kwargs in ENVS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, **kwargs)
