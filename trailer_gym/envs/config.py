"""Task configs as gym.make keyword arguments: drawn ranges, typed fields, and their documentation.

A task config is a frozen dataclass whose fields are the env's keyword arguments. ``build_config``
turns ``gym.make`` keywords into one (unknown names and wrong types are errors naming the argument),
``document_config`` writes the field table into the env's docstring and signature.
"""

from __future__ import annotations

import dataclasses
import inspect
import io
import numbers
import tokenize
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode

from trailer_gym.common.validation import boolean, integer, real

OBS_BOUND = 100.0  # observation bound in scaled units (documented; observations are clipped to it)


@dataclass(frozen=True)
class Range:
    """A uniform distribution [low, high] (low == high: fixed)."""

    low: float
    high: float

    def __post_init__(self):
        low = real("Range.low", self.low)
        real("Range.high", self.high, low, unit="(>= low)")

    def sample(self, rng: np.random.Generator) -> float:
        return float(self.low if self.low == self.high else rng.uniform(self.low, self.high))


def range_field(low, high):
    """A dataclass field defaulting to a fresh Range(low, high) (the task configs' drawn quantities)."""
    return field(default_factory=lambda: Range(low, high))


def field_names(config_cls) -> set[str]:
    """The field names of a config dataclass: the keyword arguments its env accepts."""
    return {f.name for f in dataclasses.fields(config_cls)}


def reject_unknown(kwargs: dict[str, Any], allowed: set[str], env_id: str) -> None:
    """TypeError naming the keywords of ``kwargs`` outside ``allowed`` (and listing the allowed ones)."""
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise TypeError(f"{env_id}: unknown argument(s) {unknown}; allowed: {sorted(allowed)}")


def build_config(cls, env_id: str, defaults: dict[str, Any], kwargs: dict[str, Any], fixed: set[str] = frozenset()):
    """A task config from gym.make keyword arguments: unknown names (and the env's ``fixed`` fields)
    are an error; ranges may be given as (low, high) tuples or a single number; ``defaults`` are the
    env's own values for fields it does not take from the config class."""
    reject_unknown(kwargs, field_names(cls) - set(fixed), env_id)
    template = cls(**defaults)
    types = {f.name: f.type for f in dataclasses.fields(cls)}
    values = dict(kwargs)
    for key, value in kwargs.items():
        if isinstance(getattr(template, key), Range) and not isinstance(value, Range):
            values[key] = parse_range(key, value)
        else:
            values[key] = checked_field(key, types[key], value)
    return cls(**{**defaults, **values})


def parse_range(key: str, value) -> Range:
    """A Range from one number (fixed) or a (low, high) pair of finite numbers with low <= high."""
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


def checked_field(key: str, annotation: Any, value):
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


def field_comments(cls) -> dict[str, str]:
    """The trailing comment of each field line in the dataclass's source (its meaning and unit)."""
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


def format_default(value: Any) -> str:
    """A default as the table shows it: ``TrailerParams()`` for an unchanged dataclass, short floats."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = dataclasses.fields(value)
        if all(f.default is not dataclasses.MISSING for f in fields) and value == type(value)():
            return f"{type(value).__name__}()"
        return f"{type(value).__name__}({', '.join(format_default(getattr(value, f.name)) for f in fields)})"
    if isinstance(value, float):
        text = repr(value)
        return text if len(text) <= 10 else f"{value:.6g}"
    return repr(value)


def config_table(cls, defaults: dict[str, Any] | None = None, fixed: set[str] = frozenset()) -> str:
    """A markdown table of a task config's fields -- name, default (with the env's ``defaults``),
    meaning and unit (the field's comment) -- for the env docstrings (``help(env.unwrapped)``)."""
    template = cls(**(defaults or {}))
    comments = field_comments(cls)
    rows = ["| argument | default | meaning [unit] |", "|---|---|---|"]
    for f in dataclasses.fields(cls):
        if f.name in fixed:
            continue
        meaning = comments.get(f.name) or (f"weight of the reward term {f.name[2:]}" if f.name.startswith("w_")
                                           else "")
        rows.append(f"| `{f.name}` | `{format_default(getattr(template, f.name))}` | {meaning} |")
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
