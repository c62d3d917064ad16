"""Basin of attraction of the suitcase's rectilinear motion in the (v, d0) plane (seed paper Fig. 2b).

``survives`` / ``critical_obstacle`` / ``basin_boundary``: one run, the bisection at one speed, and
at several. ``chunked_basin_boundary`` and ``survival_grid`` cut the same work into chunks for an
executor (in-process or Ray tasks, ``trailer_gym.trailer.sweeps.run_chunked``; the same bits either
way). The end of the module gives the numbers behind Figs. 2a and 2b (``trailer_gym.figures``
draws them): their scenarios ``FIG2A`` / ``FIG2B``, the crossings, and the basin chart.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from trailer_gym.common.executors import Executor
from trailer_gym.common.validation import integer, one_of, real
from trailer_gym.suitcase import spatial
from trailer_gym.suitcase.params import SuitcaseParams
from trailer_gym.suitcase.simulation import MAX_SPEED, SIDES, SuitcaseObstacle, SuitcaseResult, simulate_suitcase
from trailer_gym.trailer.sweeps import run_chunked

MIN_TOL = 1e-9  # [m] bisection tolerance floor: far below the model's accuracy, above float spacing at 4 cm


def largest_obstacle(params: SuitcaseParams) -> float:
    """The largest obstacle diameter d0 [m] searched, 1.5 wheel radii (see ``critical_obstacle``)."""
    return 1.5 * params.wheel_radius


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
    hi = largest_obstacle(params)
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


def _speed_list(speeds) -> list[float]:
    values = np.asarray(speeds)
    if values.ndim != 1 or values.dtype.kind not in "fiu":
        raise TypeError(f"speeds must be a 1-d sequence of real numbers, got {speeds!r}")
    return [float(v) for v in values]


def basin_boundary(params: SuitcaseParams, speeds, **kwargs) -> np.ndarray:
    """critical_obstacle at each speed: the boundary of the basin of attraction (Fig. 2b)."""
    return np.array([critical_obstacle(params, v, **kwargs) for v in _speed_list(speeds)])


def _boundary_chunk(speeds: list[float], params: SuitcaseParams, kwargs: dict[str, Any]) -> list[float]:
    return basin_boundary(params, speeds, **kwargs).tolist()


def chunked_basin_boundary(params: SuitcaseParams, speeds: Sequence[float], chunk_size: int = 4,
                           executor: str | Executor | None = None, **kwargs) -> np.ndarray:
    """``basin_boundary`` split by speed into chunks for ``executor`` (``kwargs``: tol, t_end, side, distance,
    max_iter of ``critical_obstacle``); a chunk that raises is reported as ``SweepError``."""
    return np.array(run_chunked(_boundary_chunk, _speed_list(speeds), (params, kwargs), chunk_size, executor))


def _survival_chunk(points: list[tuple[float, float]], params: SuitcaseParams, kwargs: dict[str, Any]) -> list[bool]:
    return [survives(params, v, d, **kwargs) for v, d in points]


def survival_grid(params: SuitcaseParams, speeds: Sequence[float], d0s: Sequence[float], chunk_size: int = 16,
                  executor: str | Executor | None = None, **kwargs) -> np.ndarray:
    """Brute force over (v, d0): True where the suitcase survives; shape (len(speeds), len(d0s))
    (``kwargs``: t_end, side, distance of ``survives``)."""
    points = [(float(v), float(d)) for v in speeds for d in d0s]
    rows = run_chunked(_survival_chunk, points, (params, kwargs), chunk_size, executor)
    return np.array(rows, bool).reshape(len(speeds), len(d0s))


def knee_speed(params: SuitcaseParams, d0: float, v_lo: float, v_hi: float, tol: float, **kwargs) -> float:
    """The speed in [v_lo, v_hi] where the obstacle d0 stops being survived, to ``tol`` m/s (bisection;
    v_lo must survive; ``kwargs``: t_end, side, distance of ``survives``)."""
    while v_hi - v_lo > tol:
        mid = 0.5 * (v_lo + v_hi)
        v_lo, v_hi = (mid, v_hi) if survives(params, mid, d0, **kwargs) else (v_lo, mid)
    return v_lo


# ---------------------------------------------------------------------------------------------
# The numbers of Figs. 2a and 2b

# Fig. 2a: the default (cabin-case) suitcase over a cylinder under its left wheel, 0.3 m of belt
# ahead. d0 = 45 mm is the largest obstacle the profile allows (1.5 wheel radii, largest_obstacle); it
# is survived up to ~1.2 m/s: at 1.0 m/s the suitcase rocks (6 impacts) and settles, at 1.3 m/s it
# overturns (d0_crit(1.3) ~ 36 mm, so both cases sit well clear of the basin boundary).
FIG2A = dict(d0=0.045, side="left", distance=0.3, survive_speed=1.0, overturn_speed=1.3, t_end=1.5, dt=1e-3)

# Fig. 2b: the basin of the rectilinear motion in (v, d0), the same obstacle placement as Fig. 2a.
FIG2B = dict(v_min=0.25, v_max=3.0, t_end=5.0, d0_min=1e-3)


def fig2_params() -> SuitcaseParams:
    """The default SuitcaseParams: the documented cabin-size case (the seed paper's is unpublished)."""
    return SuitcaseParams()


def fig2a_obstacle() -> SuitcaseObstacle:
    return SuitcaseObstacle(FIG2A["d0"], FIG2A["side"], FIG2A["distance"])


def fig2a_run(speed: float, record_every: int = 1) -> SuitcaseResult:
    """The Fig. 2a crossing at ``speed``."""
    return simulate_suitcase(fig2_params(), FIG2A["t_end"], speed=speed, obstacle=fig2a_obstacle(), dt=FIG2A["dt"],
                             record_every=record_every)


def road_under_wheels(res: SuitcaseResult, params: SuitcaseParams, obstacle: SuitcaseObstacle) -> np.ndarray:
    """Height of the road surface (the obstacle's profile) under each wheel [m], columns (right, left)."""
    obst = obstacle.to_array(params)
    points = (np.array([-params.l, -params.b, 0.0]), np.array([-params.l, params.b, 0.0]))
    out = np.zeros((len(res.t), 2))
    for i, y in enumerate(res.state):
        R = np.array(spatial.rotation(y[0:4])).reshape(3, 3)
        for k, pk in enumerate(points):
            out[i, k] = spatial.profile(float(y[7] + (R @ pk)[0]), k, obst)[0]
    return out


def settle_time(res: SuitcaseResult) -> float | None:
    """The record [s] from which the suitcase stays on both wheels; None if it did not end "ok" or never left them."""
    left = np.nonzero(res.mode != spatial.BOTH)[0]
    if res.status != "ok" or not left.size:
        return None
    return float(res.t[min(left[-1] + 1, len(res.t) - 1)])


@dataclass(frozen=True)
class BasinChart:
    """Fig. 2b: d0_crit [m] at the bisected ``speeds`` (tolerance ``tol``, capped at ``cap`` = 1.5 r_w), and a
    brute-force check ``survived`` on ``grid_speeds`` x ``grid_d0``, of which ``disagreements`` points contradict
    the boundary (survived above d0_crit + tol, or overturned at or below d0_crit). ``knee``: the speed where the
    cap stops being survived (None if the bisected speeds do not bracket it); ``curve_speeds`` / ``curve_d0``: the
    boundary with the knee inserted; ``tail_exponent``: the slope of log d0_crit over log v for v >= 1.5 m/s
    (None with fewer than 3 such speeds)."""

    speeds: np.ndarray
    critical: np.ndarray
    tol: float
    cap: float
    grid_speeds: np.ndarray
    grid_d0: np.ndarray
    survived: np.ndarray
    disagreements: int
    knee: float | None
    curve_speeds: np.ndarray
    curve_d0: np.ndarray
    tail_exponent: float | None


def fig2b_basin_chart(n_speeds: int, tol: float, grid_every: int, n_grid_d0: int,
                      executor: str | Executor | None = None) -> BasinChart:
    """The ``FIG2B`` chart: ``n_speeds`` bisected speeds; the brute force at every ``grid_every``-th of them
    over ``n_grid_d0`` log-spaced d0 from ``FIG2B['d0_min']`` to the cap."""
    p = fig2_params()
    cap = largest_obstacle(p)
    kw = dict(t_end=FIG2B["t_end"], side=FIG2A["side"], distance=FIG2A["distance"])
    speeds = np.linspace(FIG2B["v_min"], FIG2B["v_max"], n_speeds)
    crit = chunked_basin_boundary(p, speeds, tol=tol, executor=executor, **kw)
    grid_v = speeds[::grid_every]
    grid_d = np.geomspace(FIG2B["d0_min"], cap, n_grid_d0)
    alive = survival_grid(p, grid_v, grid_d, executor=executor, **kw)
    d, dc = grid_d[None, :], crit[::grid_every][:, None]
    wrong = (alive & (d > dc + tol)) | (~alive & (d <= dc))
    full = np.nonzero(crit >= cap)[0]
    curve_v, curve_d = list(speeds), list(crit)
    knee = None
    if full.size and full[-1] + 1 < len(speeds):
        i = int(full[-1])
        knee = knee_speed(p, cap, float(speeds[i]), float(speeds[i + 1]), (speeds[1] - speeds[0]) / 64, **kw)
        curve_v.insert(i + 1, knee)
        curve_d.insert(i + 1, cap)
    tail = (speeds >= 1.5) & (crit > 0)
    slope = float(np.polyfit(np.log(speeds[tail]), np.log(crit[tail]), 1)[0]) if tail.sum() >= 3 else None
    return BasinChart(speeds, crit, tol, cap, grid_v, grid_d, alive, int(wrong.sum()), knee, np.array(curve_v),
                      np.array(curve_d), slope)
