"""Adapter: a trailer_gym native (Gymnasium) vector env seen as a Stable-Baselines3 ``VecEnv``.

The native env runs every member in one numba kernel; SB3 wants its own VecEnv API. The adapter
creates (or wraps) the native env in ``AutoresetMode.SAME_STEP`` and translates:

- ``reset()`` -> obs; the seeds of ``seed(s)`` (s + i per member) and the options of
  ``set_options`` are used by the next ``reset()`` only (SB3 >= 2 semantics); unseeded members
  keep their random stream, exactly as ``DummyVecEnv`` over single envs.
- ``step_async`` / ``step_wait`` -> (obs, rewards float32, dones bool, list of info dicts); a done
  member's info is the info of its *final* step plus ``terminal_observation`` (its true last
  observation) and ``TimeLimit.truncated`` (truncated and not terminated); the returned obs of
  that member is already the first observation of its next episode.
- ``get_attr`` / ``set_attr`` / ``env_method`` act on the single native env (the same value for
  every index); ``env_is_wrapped`` is False (there are no per-member Gymnasium wrappers).

Step for step it equals ``DummyVecEnv([lambda: gym.make(id)] * n)`` with ``seed(s)`` (tested in
tests/test_agents.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

_SKIP = {"final_obs", "final_info"}


def _item(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


class NativeVecEnv(VecEnv):
    """SB3 VecEnv over a trailer_gym native vector env (``TaskVectorEnv``) in SAME_STEP autoreset."""

    def __init__(self, env_or_id: str | gym.vector.VectorEnv, num_envs: int | None = None, **env_kwargs: Any):
        if isinstance(env_or_id, str):
            venv = gym.make_vec(env_or_id, num_envs=num_envs or 1, vectorization_mode="vector_entry_point",
                                autoreset_mode=AutoresetMode.SAME_STEP, **env_kwargs)
        else:
            venv = env_or_id
        if getattr(venv, "autoreset_mode", None) != AutoresetMode.SAME_STEP:
            raise ValueError("NativeVecEnv needs a native vector env in AutoresetMode.SAME_STEP")
        self.venv = venv
        self._actions: np.ndarray | None = None
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self.spec = getattr(venv, "spec", None)

    # ------------------------------------------------------------------ core API
    def reset(self) -> np.ndarray:
        seeds = list(self._seeds)
        options = self._options
        if all(o == options[0] for o in options):
            obs, infos = self.venv.reset(seed=seeds, options=options[0] or None)
        else:  # per-member options: the native vector env's own per-member reset
            obs, infos = self.venv.reset_members(seeds, [o or None for o in options])
        self.reset_infos = self._split(infos)
        self._reset_seeds()
        self._reset_options()
        return np.asarray(obs, dtype=self.observation_space.dtype)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs, *self.action_space.shape)

    def step_wait(self):
        obs, reward, terminated, truncated, infos = self.venv.step(self._actions)
        dones = np.asarray(terminated) | np.asarray(truncated)
        out = self._split(infos)
        if dones.any():
            final_obs, final_info = infos["final_obs"], infos["final_info"]
            for i in np.flatnonzero(dones):
                out[i] = {k: _item(v[i]) for k, v in final_info.items() if not k.startswith("_")}
                out[i]["terminal_observation"] = np.asarray(final_obs[i], dtype=self.observation_space.dtype)
                out[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                self.reset_infos[i] = {k: _item(v[i]) for k, v in infos.items()
                                       if not k.startswith("_") and k not in _SKIP}
        for i in np.flatnonzero(~dones):
            out[i]["TimeLimit.truncated"] = False
        return (np.asarray(obs, dtype=self.observation_space.dtype), np.asarray(reward, dtype=np.float32),
                dones.astype(bool), out)

    def _split(self, infos: dict) -> list[dict[str, Any]]:
        keys = [k for k in infos if not k.startswith("_") and k not in _SKIP]
        return [{k: _item(infos[k][i]) for k in keys} for i in range(self.num_envs)]

    def close(self) -> None:
        self.venv.close()

    # ------------------------------------------------------------------ minimal attribute access
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]

    @property
    def task(self):
        """The batched task (params, obs_names, SCALES) of the native env."""
        return self.venv.task
