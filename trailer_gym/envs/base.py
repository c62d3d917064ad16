"""Thin Gymnasium shells over a batched task: one code path for the single and the vector env.

A *task* holds n members as arrays and implements::

    reset_member(i, rng, options)            draw member i's episode from rng
    step(actions (n, k), active (n,) bool)   -> reward (n,), terminated (n,)
    step_infos()                              -> the last step's infos {key: (n,) array}
    step_info(i)                              -> member i's last-step info, Python scalars
    observe()                                 -> (n, obs_dim) float32
    member_info(i)                            -> dict of Python scalars (reset info, same keys)

``TaskEnv`` runs a task with n = 1, ``TaskVectorEnv`` with n = num_envs (its own time limit and
autoreset, NEXT_STEP or SAME_STEP); both call the same numba kernels, so the vector env equals N
single envs step for step.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import numbers
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode

from trailer_gym.common.validation import boolean, integer, one_of, real


def check_action(action: Any, space: gym.spaces.Box, batch: int | None = None) -> np.ndarray:
    """Validate an action (or a batch) and return it as float64 clipped to the Box bounds.

    Real numbers only (floats or ints of any precision): a complex number, a bool, a string or an
    object array is a TypeError (NumPy would silently take 1j's real part or True as 1.0); a wrong
    shape or a non-finite entry a ValueError."""
    raw = np.asarray(action)
    if raw.dtype.kind not in "fiu":
        raise TypeError(f"action must be real numbers (a float or int array of shape {space.shape}), got "
                        f"{action!r} of dtype {raw.dtype}")
    arr = raw.astype(np.float64)
    shape = space.shape if batch is None else (batch, *space.shape)
    if arr.shape != shape and not (batch is None and arr.size == 1 and space.shape == (1,)):
        raise ValueError(f"action must have shape {shape}, got {arr.shape}")
    arr = arr.reshape(shape)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"action must be finite, got {action!r}")
    return np.clip(arr, space.low, space.high)


def reject_unknown(kwargs: dict[str, Any], allowed: set[str], env_id: str) -> None:
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise TypeError(f"{env_id}: unknown argument(s) {unknown}; allowed: {sorted(allowed)}")


def build_config(cls, env_id: str, defaults: dict[str, Any], kwargs: dict[str, Any], fixed: set[str] = frozenset()):
    """A task config from gym.make keyword arguments: unknown names are an error; ranges may be
    given as (low, high) tuples or a single number."""
    from trailer_gym.envs.trailer_task import Range

    reject_unknown(kwargs, cls.field_names() - set(fixed), env_id)
    template = cls(**defaults)
    types = {f.name: f.type for f in dataclasses.fields(cls)}
    values = dict(kwargs)
    for key, value in kwargs.items():
        if isinstance(getattr(template, key), Range) and not isinstance(value, Range):
            values[key] = _range(key, value)
        else:
            values[key] = _typed(key, types[key], value)
    return cls(**{**defaults, **values})


def _range(key: str, value) -> Any:
    from trailer_gym.envs.trailer_task import Range

    allowed = "a number or a (low, high) pair of finite numbers with low <= high"
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
        low = high = value
    elif isinstance(value, (tuple, list, np.ndarray)) and len(value) == 2:
        low, high = value
    else:
        raise TypeError(f"{key} must be {allowed}, got {value!r}")
    low, high = real(f"{key}[0] (low)", low), real(f"{key}[1] (high)", high)
    if not low <= high:
        raise ValueError(f"{key} must be {allowed}, got ({low}, {high})")
    return Range(low, high)


def _typed(key: str, annotation: Any, value):
    """Check a gym.make keyword against the config field's declared type (bool, int, float, str):
    "False" is not a bool, 2.5 not an int, NaN no float of a config."""
    name = annotation if isinstance(annotation, str) else getattr(annotation, "__name__", "")
    if name == "bool":
        return boolean(key, value)
    if name == "int":
        return integer(key, value)
    if name == "float":
        return real(key, value, finite=False)  # inf is meaningful for some fields; each config checks ranges
    if name == "str" and not isinstance(value, str):
        raise TypeError(f"{key} must be a str, got {value!r} ({type(value).__name__})")
    return value


def _field_comments(cls) -> dict[str, str]:
    """The trailing comment of each field line in the dataclass's source (its meaning and unit)."""
    import io
    import tokenize

    out: dict[str, str] = {}
    try:
        source = inspect.getsource(cls)
    except (OSError, TypeError):
        return out
    line_field: dict[int, str] = {}
    tokens = list(tokenize.generate_tokens(io.StringIO(source).readline))
    for k, tok in enumerate(tokens[:-1]):
        if tok.type == tokenize.NAME and tokens[k + 1].string == ":" and tok.start[1] == 4:
            line_field[tok.start[0]] = tok.string
        elif tok.type == tokenize.COMMENT and tok.start[0] in line_field:
            out[line_field[tok.start[0]]] = tok.string.lstrip("#").strip()
    return out


def _format_default(value: Any) -> str:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = dataclasses.fields(value)
        if all(f.default is not dataclasses.MISSING for f in fields) and value == type(value)():
            return f"{type(value).__name__}()"
        return f"{type(value).__name__}({', '.join(_format_default(getattr(value, f.name)) for f in fields)})"
    if isinstance(value, float):
        text = repr(value)
        return text if len(text) <= 10 else f"{value:.6g}"
    return repr(value)


def config_table(cls, defaults: dict[str, Any] | None = None, fixed: set[str] = frozenset()) -> str:
    """A markdown table of a task config's fields -- name, default (with the env's ``defaults``),
    meaning and unit (the field's comment) -- for the env docstrings (``help(env.unwrapped)``)."""
    template = cls(**(defaults or {}))
    comments = _field_comments(cls)
    rows = ["| argument | default | meaning [unit] |", "|---|---|---|"]
    for f in dataclasses.fields(cls):
        if f.name in fixed:
            continue
        meaning = comments.get(f.name) or (f"weight of the reward term {f.name[2:]}" if f.name.startswith("w_")
                                           else "")
        rows.append(f"| `{f.name}` | `{_format_default(getattr(template, f.name))}` | {meaning} |")
    return "\n".join(rows)


#: the parameters before the config fields in the envs' signatures (``document_config``)
SINGLE_ENV_PARAMS = (inspect.Parameter("render_mode", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None),)
VECTOR_ENV_PARAMS = (
    inspect.Parameter("num_envs", inspect.Parameter.POSITIONAL_OR_KEYWORD),
    inspect.Parameter("autoreset_mode", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=AutoresetMode.NEXT_STEP),
    inspect.Parameter("max_episode_steps", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None),
    inspect.Parameter("render_mode", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None))


def document_config(env_cls, config_cls, defaults: dict[str, Any] | None = None, fixed: set[str] = frozenset(),
                    extra: tuple[inspect.Parameter, ...] = SINGLE_ENV_PARAMS):
    """Append the config's field table to ``env_cls``'s docstring (section "## Config fields") and give
    its ``__init__`` a signature with every field as a keyword argument, so that ``help()`` and
    ``inspect.signature`` show the arguments hidden behind ``**kwargs``. Returns ``env_cls``."""
    table = config_table(config_cls, defaults, fixed)
    indent = "    "
    section = (f"\n{indent}## Config fields\n\n{indent}Keyword arguments of `gym.make` (fields of "
               f"`{config_cls.__name__}`; defaults as this env sets them):\n\n"
               + "\n".join(indent + row for row in table.splitlines()) + "\n")
    env_cls.__doc__ = (env_cls.__doc__ or "").rstrip() + "\n" + section
    template = config_cls(**(defaults or {}))
    init = env_cls.__dict__.get("__init__")
    if init is not None:
        params = [inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD), *extra]
        params += [inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=getattr(template, f.name),
                                     annotation=f.type)
                   for f in dataclasses.fields(config_cls) if f.name not in fixed]
        init.__signature__ = inspect.Signature(params)
    return env_cls


class TaskEnv(gym.Env):
    """Single environment: a task with one member; subclasses call ``_setup`` in __init__."""

    task: Any

    def _setup(self, config: Any, task: Any, render_mode: str | None) -> None:
        self.config, self.task = config, task
        self.observation_space, self.action_space = task.observation_space, task.action_space
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(1 / config.control_dt)}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        _check_seed("seed", seed)
        super().reset(seed=seed)
        self.task.reset_member(0, self.np_random, options)
        self._has_reset = True
        return self.task.observe()[0].copy(), self.task.member_info(0)

    def step(self, action):
        if not getattr(self, "_has_reset", False):
            raise gym.error.ResetNeeded("call reset() before step(): the episode has not been drawn yet")
        act = check_action(action, self.action_space)[None]
        reward, terminated = self.task.step(act, _ONE)
        info = self.task.step_info(0)
        if self.render_mode == "human":
            self.render()
        return self.task.observe()[0].copy(), float(reward[0]), bool(terminated[0]), False, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        return self.renderer.render(self.task, 0, self.render_mode)

    @property
    def renderer(self):
        if getattr(self, "_renderer", None) is None:
            from trailer_gym.envs.rendering import Renderer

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

    task: Any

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

    def _reset_member(self, i: int, seed: int | None, options: dict | None) -> None:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        self.task.reset_member(i, self._rngs[i], options)
        self._elapsed[i] = 0

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        if seed is None or isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            _check_seed("seed", seed)
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            if not isinstance(seed, (list, tuple, np.ndarray)):
                raise TypeError(f"seed must be None, an integer >= 0 or a list of {self.num_envs} of them, got {seed!r}")
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be a list of num_envs = {self.num_envs} seeds, got {len(seeds)}")
            for i, s in enumerate(seeds):
                _check_seed(f"seed[{i}]", s)
        for i, s in enumerate(seeds):
            self._reset_member(i, s, options)
        self._needs_reset[:] = False
        infos: dict[str, Any] = {}
        for i in range(self.num_envs):
            infos = self._add_info(infos, self.task.member_info(i), i)
        return self.task.observe().copy(), infos

    def step(self, actions):
        if self._rngs[0] is None:
            raise gym.error.ResetNeeded("call reset() before step(): no episode has been drawn yet")
        acts = check_action(actions, self.single_action_space, self.num_envs)
        resetting = self._needs_reset.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP else np.zeros(self.num_envs, bool)
        active = ~resetting
        reward, terminated = self.task.step(acts, active)
        step_infos = self.task.step_infos()
        self._elapsed[active] += 1
        truncated = active & (self._elapsed >= self.max_episode_steps)
        terminated = terminated & active
        reward = np.where(active, reward, 0.0)
        infos = {key: value for key, value in step_infos.items()}
        for key in step_infos:
            infos["_" + key] = np.ones(self.num_envs, dtype=bool)
        done = terminated | truncated
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            for i in np.flatnonzero(resetting):
                self._reset_member(i, None, None)
                self._overwrite_info(infos, self.task.member_info(i), i)
            obs = self.task.observe().copy()
            self._needs_reset = done
        else:
            obs = self.task.observe().copy()
            if done.any():
                final_obs = np.full(self.num_envs, None, dtype=object)
                final_info: dict[str, Any] = {}
                for i in np.flatnonzero(done):
                    final_obs[i] = obs[i].copy()
                    final_info = self._add_info(final_info, {k: _item(v[i]) for k, v in step_infos.items()}, i)
                    self._reset_member(i, None, None)
                    self._overwrite_info(infos, self.task.member_info(i), i)
                infos["final_obs"], infos["_final_obs"] = final_obs, done.copy()
                infos["final_info"], infos["_final_info"] = final_info, done.copy()
                obs = self.task.observe().copy()
        return obs, reward, terminated, truncated, infos

    @staticmethod
    def _overwrite_info(infos: dict, member_info: dict, i: int) -> None:
        for key, value in member_info.items():
            infos[key][i] = value


_ONE = np.ones(1, dtype=bool)


def _check_seed(name: str, seed) -> None:
    if seed is not None:
        integer(name, seed, 0)


def _item(value):
    return value.item() if isinstance(value, np.generic) else value
