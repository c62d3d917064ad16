"""Validation shared by the frozen parameter dataclasses: errors name the field, unit and range."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable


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
