"""Basin of attraction of the suitcase's rectilinear motion in the (v, d0) plane (seed paper Fig. 2b)."""

from __future__ import annotations

import math

import numpy as np

from .params import SuitcaseParams
from .simulation import SuitcaseObstacle, simulate_suitcase


def survives(params: SuitcaseParams, speed: float, d0: float, t_end: float = 5.0, side: str = "left",
             distance: float = 0.3) -> bool:
    """True if the suitcase pulled at ``speed`` over a cylinder of diameter d0 does not overturn."""
    res = simulate_suitcase(params, t_end, speed=speed, obstacle=SuitcaseObstacle(d0, side, distance))
    if res.status not in ("ok", "overturned"):
        raise RuntimeError(f"suitcase run ended with status {res.status!r} at v={speed}, d0={d0}")
    return res.status == "ok"


def critical_obstacle(params: SuitcaseParams, speed: float, tol: float = 2e-4, t_end: float = 5.0,
                      side: str = "left", distance: float = 0.3) -> float:
    """The largest survived obstacle diameter d0 [m] at ``speed`` (bisection on d0).

    Searched in (0, 1.5 r_w]: the profile of §8.5 needs d0 < 2 r_w, and its entry slope
    2 sqrt(r_w r0) / (r_w - r0) grows without bound towards that limit (6.9 at 1.5 r_w). Returns 0.0
    if even ``tol`` is not survived and the upper end if everything below it is. Assumes, as the seed paper's
    experiments found, that survival is monotone in d0 at a fixed speed.
    """
    if not (math.isfinite(speed) and speed >= 0):
        raise ValueError(f"speed must be a finite number >= 0 m/s, got {speed!r}")
    hi = 1.5 * params.wheel_radius
    lo = tol
    if not survives(params, speed, lo, t_end, side, distance):
        return 0.0
    if survives(params, speed, hi, t_end, side, distance):
        return hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if survives(params, speed, mid, t_end, side, distance):
            lo = mid
        else:
            hi = mid
    return lo


def basin_boundary(params: SuitcaseParams, speeds, **kwargs) -> np.ndarray:
    """critical_obstacle at each speed: the boundary of the basin of attraction (Fig. 2b)."""
    return np.array([critical_obstacle(params, float(v), **kwargs) for v in speeds])
