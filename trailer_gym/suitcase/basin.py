"""Basin of attraction of the suitcase's rectilinear motion in the (v, d0) plane (seed paper Fig. 2b)."""

from __future__ import annotations

import math
import warnings

import numpy as np

from trailer_gym.common.validation import integer, one_of, real
from trailer_gym.suitcase.params import SuitcaseParams
from trailer_gym.suitcase.simulation import MAX_SPEED, SIDES, SuitcaseObstacle, simulate_suitcase

MIN_TOL = 1e-9  # [m] bisection tolerance floor: far below the model's accuracy, above float spacing at 4 cm


def survives(params: SuitcaseParams, speed: float, d0: float, t_end: float = 5.0, side: str = "left",
             distance: float = 0.3) -> bool:
    """True if the suitcase pulled at ``speed`` over a cylinder of diameter d0 does not overturn
    (arguments checked by ``simulate_suitcase`` and ``SuitcaseObstacle``; a diverged run is a RuntimeError)."""
    res = simulate_suitcase(params, t_end, speed=speed, obstacle=SuitcaseObstacle(d0, side, distance))
    if res.status not in ("ok", "rolled_over"):
        raise RuntimeError(f"suitcase run ended with status {res.status!r} at v={speed}, d0={d0}")
    return res.status == "ok"


def critical_obstacle(params: SuitcaseParams, speed: float, tol: float = 2e-4, t_end: float = 5.0,
                      side: str = "left", distance: float = 0.3, max_iter: int = 60) -> float:
    """The largest survived obstacle diameter d0 [m] at ``speed`` (bisection on d0).

    Searched in (0, 1.5 r_w]: the profile of docs/suitcase.md#obstacle-profile needs d0 < 2 r_w, and its entry slope
    2 sqrt(r_w r0) / (r_w - r0) grows without bound towards that limit (6.9 at 1.5 r_w). Returns 0.0
    if even ``tol`` is not survived and the upper end if everything below it is. Assumes, as the seed paper's
    experiments found, that survival is monotone in d0 at a fixed speed.

    ``tol`` [m] in [1e-9, 0.375 r_w] (the bracket's final width; 1e-9 m is far below the model's
    accuracy, and near 4 cm floats are spaced 7e-18 m apart, so a smaller tol could never be reached);
    ``speed`` in [0, MAX_SPEED] m/s; ``t_end`` in (0, 3600] s; ``distance`` >= 0 m; at most
    ``max_iter`` (an integer >= 1) bisections: if they end before the bracket is ``tol`` wide, a
    RuntimeWarning says so and the lower end (survived) is returned.
    """
    if not isinstance(params, SuitcaseParams):
        raise TypeError(f"params must be a SuitcaseParams, got {type(params).__name__}")
    hi = 1.5 * params.wheel_radius
    speed = real("speed", speed, 0.0, MAX_SPEED, unit="m/s")
    tol = real("tol", tol, MIN_TOL, hi / 4, unit="m")
    t_end = real("t_end", t_end, 0.0, 3600.0, low_open=True, unit="s")
    one_of("side", side, tuple(SIDES))
    distance = real("distance", distance, 0.0, None, unit="m")
    max_iter = integer("max_iter", max_iter, 1)
    lo = tol
    if not survives(params, speed, lo, t_end, side, distance):
        return 0.0
    if survives(params, speed, hi, t_end, side, distance):
        return hi
    for _ in range(max_iter):
        if hi - lo <= tol:
            return lo
        mid = 0.5 * (lo + hi)
        if survives(params, speed, mid, t_end, side, distance):
            lo = mid
        else:
            hi = mid
    if hi - lo > tol:
        warnings.warn(f"critical_obstacle stopped after max_iter = {max_iter} bisections with the bracket "
                      f"[{lo:.6g}, {hi:.6g}] m wider than tol = {tol:g} m; returning its lower end",
                      RuntimeWarning, stacklevel=2)
    return lo


def basin_boundary(params: SuitcaseParams, speeds, **kwargs) -> np.ndarray:
    """critical_obstacle at each speed: the boundary of the basin of attraction (Fig. 2b)."""
    values = np.asarray(speeds)
    if values.ndim != 1 or values.dtype.kind not in "fiu":
        raise TypeError(f"speeds must be a 1-d sequence of real numbers, got {speeds!r}")
    return np.array([critical_obstacle(params, float(v), **kwargs) for v in values])
