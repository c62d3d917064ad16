"""Thin Gymnasium shells over a batched task: one code path for the single and the vector env.

``TaskEnv`` runs a ``Task`` with n = 1, ``TaskVectorEnv`` with n = num_envs (its own time limit and
autoreset, NEXT_STEP or SAME_STEP); both call the same numba kernels, so the vector env equals N
single envs step for step. The shells talk to the task through the ``Task`` protocol only.
"""

from __future__ import annotations

import functools
import inspect
from typing import Any, Protocol, Sequence

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode

from trailer_gym.common.validation import integer, one_of
from trailer_gym.envs.scene import Scene


class Task(Protocol):
    """n members of one task as arrays; what the shells and the renderer need of it.

    ``infos()`` describes each member's latest event: after ``reset_members`` its reward terms are 0
    and its termination cause ""; so the reset info and the step info have the same keys.
    """

    config: Any  # the task config (the shells read ``config.control_dt``)
    n: int  # number of members
    observation_space: gym.spaces.Box  # of one member
    action_space: gym.spaces.Box  # of one member

    def reset_members(self, members: Sequence[int], rngs: Sequence[np.random.Generator],
                      options: Sequence[dict | None]) -> None:
        """Draw a new episode for each member ``members[k]`` from ``rngs[k]``, fixed by ``options[k]``."""

    def observe(self) -> np.ndarray:
        """The observations of all members, (n, obs_dim) float32 (a fresh array)."""

    def step(self, actions: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One control step of the members with ``active`` (n,) set: actions (n, k) clipped to the
        action space -> reward (n,), terminated (n,) (0 and False for the others)."""

    def infos(self) -> dict[str, np.ndarray]:
        """The info of every member's latest reset or step, {key: (n,) array}."""

    def scene(self, i: int) -> Scene:
        """What a frame of member i shows (``trailer_gym.envs.scene``)."""


def check_action(action: Any, space: gym.spaces.Box, batch: int | None = None) -> np.ndarray:
    """Validate an action (or a batch) and return it as float64 clipped to the Box bounds.

    Real numbers only (floats or ints of any precision): a complex number, a bool, a string or an
    object array is a TypeError (NumPy would silently take 1j's real part or True as 1.0); a wrong
    shape (a ragged nested list included) or a non-finite entry a ValueError."""
    shape = space.shape if batch is None else (batch, *space.shape)
    try:
        raw = np.asarray(action)
    except ValueError:  # NumPy's "inhomogeneous shape" of a ragged nested list, which names no argument
        raise ValueError(f"action must have shape {shape} (a ragged nested sequence has none), "
                         f"got {action!r}") from None
    if raw.dtype.kind not in "fiu":
        raise TypeError(f"action must be real numbers (a float or int array of shape {space.shape}), got "
                        f"{action!r} of dtype {raw.dtype}")
    arr = raw.astype(np.float64)
    if arr.shape != shape and not (batch is None and arr.size == 1 and space.shape == (1,)):
        raise ValueError(f"action must have shape {shape}, got {arr.shape}")
    arr = arr.reshape(shape)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"action must be finite, got {action!r}")
    return np.clip(arr, space.low, space.high)


class TaskEnv(gym.Env):
    """Single environment: a task with one member; subclasses call ``_setup`` in __init__."""

    task: Task

    def _setup(self, config: Any, task: Task, render_mode: str | None) -> None:
        self.config, self.task = config, task
        self.observation_space, self.action_space = task.observation_space, task.action_space
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(1 / config.control_dt)}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=_check_seed("seed", seed))  # gymnasium takes Python ints only: np.int64(3) -> 3
        self.task.reset_members([0], [self.np_random], [options])
        self._has_reset = True
        return self.task.observe()[0], self._info()

    def step(self, action):
        if not getattr(self, "_has_reset", False):
            raise gym.error.ResetNeeded("call reset() before step(): the episode has not been drawn yet")
        act = check_action(action, self.action_space)[None]
        reward, terminated = self.task.step(act, _ONE)
        info = self._info()
        if self.render_mode == "human":
            self.render()
        return self.task.observe()[0], float(reward[0]), bool(terminated[0]), False, info

    def _info(self) -> dict:
        return {key: _item(value[0]) for key, value in self.task.infos().items()}

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        return self.renderer.render(self.task.scene(0), self.render_mode)

    @property
    def renderer(self):
        if getattr(self, "_renderer", None) is None:
            from trailer_gym.envs.rendering import Renderer  # pygame only when a frame is asked for

            self._renderer = Renderer(self.metadata["render_fps"])
        return self._renderer

    def close(self):
        if getattr(self, "_renderer", None) is not None:
            self._renderer.close()
            self._renderer = None


class TaskVectorEnv(gym.vector.VectorEnv):
    """Native vector environment: a task with num_envs members, time limit and autoreset built in.

    Every subclass's ``__init__`` checks ``num_envs`` (an integer >= 1) and ``max_episode_steps``
    (None: the env's default, else an integer >= 1) before it runs (``__init_subclass__``), so
    ``max_episode_steps=0`` cannot turn into the default through ``0 or default``."""

    task: Task

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        init = cls.__dict__.get("__init__")
        if init is None:
            return
        signature = inspect.signature(init)

        @functools.wraps(init)
        def checked_init(self, *args, **kw):
            arguments = signature.bind(self, *args, **kw).arguments
            if "num_envs" in arguments:
                integer("num_envs", arguments["num_envs"], 1)
            if arguments.get("max_episode_steps") is not None:
                integer("max_episode_steps", arguments["max_episode_steps"], 1)
            init(self, *args, **kw)

        cls.__init__ = checked_init

    def _init_task(self, make_config, task_cls, num_envs: int, max_episode_steps: int | None, default_steps: int,
                   autoreset_mode: AutoresetMode | str, render_mode: str | None) -> None:
        """The subclasses' __init__: refuse rendering, build the config (``make_config()``) and the task
        with num_envs members, then ``_setup`` (max_episode_steps None: ``default_steps``)."""
        if render_mode is not None:
            raise ValueError("the native vector env does not render; use a single env with render_mode")
        self.config = make_config()
        self.task = task_cls(self.config, num_envs)
        self._setup(num_envs, default_steps if max_episode_steps is None else max_episode_steps, autoreset_mode)
        self.render_mode = None

    def _setup(self, num_envs: int, max_episode_steps: int, autoreset_mode: AutoresetMode | str) -> None:
        num_envs = integer("num_envs", num_envs, 1)
        max_episode_steps = integer("max_episode_steps", max_episode_steps, 1)
        modes = {m.value: m for m in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)}
        if isinstance(autoreset_mode, AutoresetMode):
            mode = autoreset_mode
        else:
            one_of("autoreset_mode", autoreset_mode, tuple(modes))
            mode = modes[autoreset_mode]
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode must be NEXT_STEP or SAME_STEP, got {mode}")
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.autoreset_mode = mode
        self.num_envs = num_envs
        self.single_observation_space = self.task.observation_space
        self.single_action_space = self.task.action_space
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._needs_reset = np.zeros(num_envs, dtype=bool)
        self._rngs: list[np.random.Generator | None] = [None] * num_envs

    def _redraw(self, members: Sequence[int], seeds: Sequence[int | None], options: Sequence[dict | None]) -> None:
        """New episodes for ``members``; a member's seed None continues its own random stream."""
        for i, seed in zip(members, seeds):
            if seed is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seed)
        self.task.reset_members(members, [self._rngs[i] for i in members], options)
        self._elapsed[list(members)] = 0

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """Reset every member: ``seed`` an integer (member i gets seed + i), a list of num_envs seeds or
        None; the same ``options`` for every member (``reset_members`` takes one per member)."""
        if seed is None or isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            _check_seed("seed", seed)
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            if not isinstance(seed, (list, tuple, np.ndarray)):
                raise TypeError(f"seed must be None, an integer >= 0 or a list of {self.num_envs} of them, "
                                f"got {seed!r}")
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be a list of num_envs = {self.num_envs} seeds, got {len(seeds)}")
        return self.reset_members(seeds, [options] * self.num_envs)

    def reset_members(self, seeds: Sequence[int | None], options: Sequence[dict | None]):
        """Reset every member i with its own ``seeds[i]`` (None: continue its random stream) and
        ``options[i]`` (reset options or None) -> (observations, infos) as ``reset``."""
        for name, values in (("seeds", seeds), ("options", options)):
            if len(values) != self.num_envs:
                raise ValueError(f"{name} must hold num_envs = {self.num_envs} entries, got {len(values)}")
        seeds = [_check_seed(f"seed[{i}]", s) for i, s in enumerate(seeds)]  # Python ints for gymnasium's seeding
        self._redraw(range(self.num_envs), seeds, options)
        self._needs_reset[:] = False
        return self.task.observe(), _with_masks(self.task.infos())

    def step(self, actions):
        if self._rngs[0] is None:
            raise gym.error.ResetNeeded("call reset() before step(): no episode has been drawn yet")
        acts = check_action(actions, self.single_action_space, self.num_envs)
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            resetting = self._needs_reset.copy()
        else:
            resetting = np.zeros(self.num_envs, bool)
        active = ~resetting
        reward, terminated = self.task.step(acts, active)
        self._elapsed[active] += 1
        truncated = active & (self._elapsed >= self.max_episode_steps)
        terminated = terminated & active
        reward = np.where(active, reward, 0.0)
        done = terminated | truncated
        extra: dict[str, Any] = {}
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._autoreset(np.flatnonzero(resetting))
            self._needs_reset = done
        elif done.any():
            ending, step_infos = self.task.observe(), self.task.infos()
            final_obs = np.full(self.num_envs, None, dtype=object)
            final_info: dict[str, Any] = {}
            for i in np.flatnonzero(done):
                final_obs[i] = ending[i]
                final_info = self._add_info(final_info, {k: _item(v[i]) for k, v in step_infos.items()}, i)
            self._autoreset(np.flatnonzero(done))
            extra = {"final_obs": final_obs, "_final_obs": done.copy(), "final_info": final_info,
                     "_final_info": done.copy()}
        return self.task.observe(), reward, terminated, truncated, {**_with_masks(self.task.infos()), **extra}

    def _autoreset(self, members: np.ndarray) -> None:
        """Autoreset: new episodes for ``members`` from their own random streams, without options."""
        if len(members):
            self._redraw(members.tolist(), [None] * len(members), [None] * len(members))


_ONE = np.ones(1, dtype=bool)


def _with_masks(infos: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The vector env's info format: every key with its "_key" mask (here: every member has it)."""
    n = len(next(iter(infos.values())))
    return {**infos, **{"_" + key: np.ones(n, dtype=bool) for key in infos}}


def _check_seed(name: str, seed) -> int | None:
    """``seed`` as a Python int (a NumPy integer converted: gymnasium's seeding refuses np.int64) or None."""
    return None if seed is None else integer(name, seed, 0)


def _item(value):
    return value.item() if isinstance(value, np.generic) else value
