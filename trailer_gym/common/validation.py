"""Validation shared by the frozen parameter dataclasses: errors name the field, unit and range."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable


def param_field(default, unit: str, meaning: str, source: str):
    """A dataclass field with its unit, meaning and the source of its default in the metadata (the
    parameter classes of the trailer and the suitcase)."""
    return dataclasses.field(default=default, metadata={"unit": unit, "meaning": meaning, "source": source})


def require(obj, name: str, ok: Callable[[float], bool], allowed: str) -> None:
    """Raise ValueError "Class.name must be <allowed> [unit], got value" unless ok(value)."""
    value = getattr(obj, name)
    if not ok(value):
        unit = next(f.metadata["unit"] for f in dataclasses.fields(obj) if f.name == name)
        raise ValueError(f"{type(obj).__name__}.{name} must be {allowed} [{unit}], got {value!r}")


def require_rigid_body_inertia(obj) -> None:
    """Principal inertias of a rigid body satisfy the triangle inequalities."""
    tx, ty, tz = obj.theta_x, obj.theta_y, obj.theta_z
    if not (tx + ty >= tz and ty + tz >= tx and tz + tx >= ty):
        raise ValueError(f"{type(obj).__name__}.theta_x, theta_y, theta_z must satisfy the triangle inequalities "
                         f"of a rigid body's principal inertias, got {tx}, {ty}, {tz} kg m^2")


# ---------------------------------------------------------------- arguments of functions and envs
# Bad input is refused where it enters, with the argument's name and its allowed range: TypeError
# for a value of the wrong kind (a string, a bool, a complex number, None), ValueError for a value
# of the right kind outside the range (NaN included).

def _range_text(low, high, low_open: bool, high_open: bool) -> str:
    low, high = (float(f"{x:.6g}") if isinstance(x, float) else x for x in (low, high))
    if low is not None and high is not None:
        return f"in {'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
    if low is not None:
        return f"{'>' if low_open else '>='} {low}"
    if high is not None:
        return f"{'<' if high_open else '<='} {high}"
    return "finite"


def real(name: str, value, low: float | None = None, high: float | None = None, *, low_open: bool = False,
         high_open: bool = False, unit: str = "", finite: bool = True) -> float:
    """``value`` as a float, or TypeError / ValueError "<name> must be a finite number in [low, high] <unit>"."""
    import math
    import numbers

    rng = _range_text(low, high, low_open, high_open)
    if finite:
        allowed = f"a finite number{'' if rng == 'finite' else ' ' + rng}"
    else:
        allowed = f"a number (not NaN){'' if rng == 'finite' else ' ' + rng}"
    allowed += f" {unit}" if unit else ""
    if isinstance(value, (bool,)) or not isinstance(value, numbers.Real) or _is_numpy_bool(value):
        raise TypeError(f"{name} must be {allowed}, got {value!r} ({type(value).__name__})")
    x = float(value)
    ok = not math.isnan(x) and (math.isfinite(x) or not finite)
    ok = ok and (low is None or (x > low if low_open else x >= low))
    ok = ok and (high is None or (x < high if high_open else x <= high))
    if not ok:
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    return x


def integer(name: str, value, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an int (a Python or NumPy integer, not a bool or a float), or TypeError / ValueError."""
    import numbers

    allowed = f"an integer {_range_text(low, high, False, False)}".replace(" finite", "")
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or _is_numpy_bool(value):
        raise TypeError(f"{name} must be {allowed}, got {value!r} ({type(value).__name__})")
    n = int(value)
    if (low is not None and n < low) or (high is not None and n > high):
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    return n


def boolean(name: str, value) -> bool:
    """``value`` if it is a bool (or a NumPy bool), else TypeError: strings like "False" are not booleans."""
    if not (isinstance(value, bool) or _is_numpy_bool(value)):
        raise TypeError(f"{name} must be a bool (True or False), got {value!r} ({type(value).__name__})")
    return bool(value)


def one_of(name: str, value, choices) -> object:
    """``value`` if it is one of ``choices``, else ValueError (TypeError for an unhashable value)."""
    if not isinstance(value, str) and isinstance(next(iter(choices)), str):
        raise TypeError(f"{name} must be one of {sorted(choices)}, got {value!r} ({type(value).__name__})")
    if value not in choices:
        raise ValueError(f"{name} must be one of {sorted(choices)}, got {value!r}")
    return value


def _is_numpy_bool(value) -> bool:
    import numpy as np

    return isinstance(value, np.bool_)


def real_type(name: str, value, allowed: str = "a real number") -> float:
    """``value`` as a float if it is a real number (Python or NumPy, not a bool), else TypeError.

    Only the kind is checked (NaN and inf pass): for values whose range is checked where they are
    used, e.g. the fields of a frozen record that several simulators share with different ranges.
    """
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Real) or _is_numpy_bool(value):
        raise TypeError(f"{name} must be {allowed}, got {value!r} ({type(value).__name__})")
    return float(value)


def instance(name: str, value, cls: type) -> object:
    """``value`` if it is an instance of ``cls``, else TypeError "<name> must be a <cls>, got <type>"."""
    if not isinstance(value, cls):
        raise TypeError(f"{name} must be a {cls.__name__}, got {value!r} ({type(value).__name__})")
    return value


def step_count(t_end: float, dt: float, limit: int, cost: str, t_name: str = "t_end") -> int:
    """Fixed steps of a run, ceil(t_end / dt); ValueError naming ``t_name`` and dt where they ask for more than
    ``limit`` (``MAX_STEPS`` of the calling simulator, whose kernel time per run ``cost`` states)."""
    if not t_end / dt <= limit:  # an overflow to inf fails too
        raise ValueError(f"{t_name} / dt must be <= MAX_STEPS = {limit:.0e} RK4 steps ({cost}), got {t_name} = "
                         f"{t_end} s / dt = {dt} s = {t_end / dt:.3g} steps: raise dt or shorten {t_name}")
    return math.ceil(t_end / dt - 1e-9)
