"""Brute-force parameter sweeps of the simulators, split into chunks that run in-process or as Ray tasks.

Every sweep here cuts its grid into chunks (``chunk_size`` points each: one call of the batched
trailer kernel, or a run of suitcase simulations / linear analyses) and hands the chunks to an
*executor*, then reassembles the results in grid order:

- ``executor=None`` (or ``"serial"``): the chunks run one after another in this process. No Ray
  needed; this is what the figures use by default.
- ``executor="ray"``: each chunk is a Ray task (``trailer_gym.scale.RayExecutor``: the ``[scale]``
  extra; ``ray.init()`` on this machine, or the cluster in ``RAY_ADDRESS``). A task whose worker or
  node dies is retried by Ray (``max_retries``); a chunk that raises is not retried, and the sweep
  raises ``SweepError`` naming it after every other chunk finished.
- any callable ``executor(fn, arg_tuples) -> [fn(*args) for args in arg_tuples]`` (e.g. a
  configured ``RayExecutor(address="ray://head:10001", max_retries=5)``).

The chunk functions are pure (inputs -> numbers) and every trailer chunk is a ``simulate_batch``
call, whose members are independent and bit-identical to single runs; so the results are
bit-equal whatever the executor and the chunk size (tested). This module never imports Ray.

Sweeps:

- ``nonlinear_chart``: brute-force stability chart over two of (any ``TrailerParams`` field, the
  speed ``"v"``): the steady roll amplitude and status of a kicked rectilinear motion at each point.
- ``stability_chart``: linear stability over (e, f) (max Re of the rightmost root over speeds), Fig. 7b.
- ``criticality_chart``: the sense of the Hopf points over (e, f) (first Lyapunov coefficient), Fig. 7c.
- ``fresh_starts`` and ``bifurcation_sweeps``: the brute-force bifurcation diagram of Fig. 7a
  (independent starts; up and down continuation sweeps, one task per direction).
- ``suitcase_basin`` and ``suitcase_survival_grid``: the suitcase's basin boundary (bisection per
  speed) and a brute-force (v, d0) survival grid, Fig. 2b.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from trailer_gym.trailer import analysis
from trailer_gym.common.executors import Executor, SweepError, serial  # noqa: F401 (SweepError: part of this API)
from trailer_gym.trailer.params import TrailerParams
from trailer_gym.trailer.simulation import initial_state, simulate_batch

DEFAULT_CHUNK = 64  # trailer runs per kernel call / task (the kernel goes parallel from 32 members on)

def resolve_executor(executor: str | Executor | None) -> Executor:
    """None / "serial" -> ``serial``; "ray" -> ``trailer_gym.scale.RayExecutor()``; a callable as is."""
    if executor is None or executor == "serial":
        return serial
    if executor == "ray":
        try:
            from trailer_gym.scale import RayExecutor
        except ImportError as exc:
            raise ImportError("executor='ray' needs Ray, the [scale] extra: pip install trailer_gym[scale]") from exc
        return RayExecutor()
    if callable(executor):
        return executor
    raise ValueError(f"executor must be None, 'serial', 'ray' or a callable, got {executor!r}")


def chunks(n: int, chunk_size: int) -> list[slice]:
    """Consecutive slices of ``range(n)``, each at most ``chunk_size`` long."""
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")
    return [slice(i, min(i + chunk_size, n)) for i in range(0, n, int(chunk_size))]


def run_chunked(fn: Callable, items: Sequence, common: tuple = (), chunk_size: int = DEFAULT_CHUNK,
                executor: str | Executor | None = None) -> list:
    """``fn(items[chunk], *common)`` for every chunk, concatenated in order (fn returns a list per chunk)."""
    items = list(items)
    args = [(items[s], *common) for s in chunks(len(items), chunk_size)]
    out: list = []
    for part in resolve_executor(executor)(fn, args):
        out.extend(part)
    return out


# ---------------------------------------------------------------------------------------------
# trailer: kicked rectilinear motion, steady amplitude

def steady_amplitude(res, window: float, static_load: float) -> tuple[float, bool]:
    """(max |phi| [deg] over the last ``window`` seconds, whether a wheel lifted off in it)."""
    tail = res.t > res.t[-1] - window
    amp = float(np.degrees(np.abs(res.q[tail, 2]).max()))
    lift = bool((res.wheel_loads[tail] < 0.01 * static_load).any())
    return amp, lift


def _kicked_runs(params: list[TrailerParams], x0: np.ndarray, t_settle: float, window: float,
                 dt: float) -> list[tuple[str, float, bool]]:
    """One kernel call: (status, amplitude [deg] or nan, lift-off) per member."""
    results = simulate_batch(params, t_settle, dt=dt, x0=x0)
    rows = []
    for p, res in zip(params, results):
        amp, lift = steady_amplitude(res, window, p.static_wheel_load) if res.ok else (math.nan, False)
        rows.append((res.status, amp, lift))
    return rows


def _chart_chunk(points: list[tuple[TrailerParams, float]], phi0: float, t_settle: float, window: float,
                 dt: float) -> list[tuple[str, float, bool]]:
    params = [p for p, _ in points]
    x0 = np.stack([initial_state(v, phi=phi0) for _, v in points])
    return _kicked_runs(params, x0, t_settle, window, dt)


def _point(p: TrailerParams, names: tuple[str, str], values: tuple[float, float]) -> tuple[TrailerParams, float]:
    speed = None
    changes = {}
    for name, value in zip(names, values):
        if name == "v":
            speed = float(value)
        else:
            changes[name] = float(value)
    return (p.replace(**changes) if changes else p), speed


def nonlinear_chart(p: TrailerParams, x_name: str, xs: Sequence[float], y_name: str, ys: Sequence[float],
                    speed: float = 20.0, phi0_deg: float = 1.0, t_settle: float = 60.0, window: float = 10.0,
                    dt: float = 2e-3, chunk_size: int = DEFAULT_CHUNK,
                    executor: str | Executor | None = None) -> dict[str, np.ndarray]:
    """Brute-force stability chart: at each (x, y) a rectilinear motion kicked by ``phi0_deg`` roll runs
    ``t_settle`` s; ``amp`` its max |phi| [deg] over the last ``window`` s (nan where it failed),
    ``lift`` a wheel lift-off in that window, ``status`` the run's status.

    ``x_name`` / ``y_name``: a ``TrailerParams`` field (e, f, k, c, k1, ...) or ``"v"`` (the towing
    speed; else every point runs at ``speed``). Arrays of shape (len(ys), len(xs)).
    """
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    names = (x_name, y_name)
    for name in names:
        if name != "v" and name not in TrailerParams.__dataclass_fields__:
            raise ValueError(f"chart axis {name!r} is neither 'v' nor a TrailerParams field")
    points = []
    for y in ys:
        for x in xs:
            q, v = _point(p, names, (x, y))
            points.append((q, speed if v is None else v))
    rows = run_chunked(_chart_chunk, points, (math.radians(phi0_deg), t_settle, window, dt), chunk_size, executor)
    shape = (len(ys), len(xs))
    return dict(amp=np.array([r[1] for r in rows]).reshape(shape), lift=np.array([r[2] for r in rows]).reshape(shape),
                status=np.array([r[0] for r in rows], dtype=object).reshape(shape))


# ---------------------------------------------------------------------------------------------
# Fig. 7a: brute-force bifurcation diagram

def _fresh_chunk(cases: list[tuple[float, float]], p: TrailerParams, t_settle: float, window: float,
                 dt: float) -> list[tuple]:
    x0 = np.stack([initial_state(v, phi=math.radians(a)) for v, a in cases])
    rows = _kicked_runs([p] * len(cases), x0, t_settle, window, dt)
    return [(v, a, status, amp, lift) for (v, a), (status, amp, lift) in zip(cases, rows)]


def fresh_starts(p: TrailerParams, speeds: np.ndarray, phi0_deg: Sequence[float], t_settle: float, window: float,
                 dt: float, chunk_size: int = DEFAULT_CHUNK, executor: str | Executor | None = None) -> list[tuple]:
    """Independent runs from rest with roll phi0 at every speed: rows (v, phi0_deg, status, amp, lift)."""
    cases = [(float(v), float(a)) for a in phi0_deg for v in speeds]
    return run_chunked(_fresh_chunk, cases, (p, t_settle, window, dt), chunk_size, executor)


def _sweep_branch(order: np.ndarray, p: TrailerParams, speeds: np.ndarray, t_settle: float, window: float,
                  dt: float, seed_deg: float, start_deg: float) -> dict:
    """One continuation sweep through ``speeds[order]`` (see ``bifurcation_sweeps``)."""
    n = len(speeds)
    seed = math.radians(seed_deg)
    x = initial_state(speeds[order[0]], phi=math.radians(start_deg))
    out = dict(amp=np.full(n, np.nan), lift=np.zeros(n, bool), status=[""] * n)
    static = p.static_wheel_load
    settled = False
    for i in order:
        x[8], x[9] = 0.0, speeds[i]
        if settled:
            x[2] += seed
        res = simulate_batch(p, t_settle, dt=dt, x0=x[None, :])[0]
        out["status"][i] = res.status
        if res.status == "ok":
            out["amp"][i], out["lift"][i] = steady_amplitude(res, window, static)
            x = np.concatenate([res.q[-1], res.qd[-1], [res.s[-1], res.v[-1]]])
            settled = out["amp"][i] < seed_deg
        else:
            x = initial_state(speeds[i])
            settled = True
    return out


def _branch_chunk(branches: list[tuple], *common) -> list[dict]:
    return [_sweep_branch(order, *common, start) for order, start in branches]


def bifurcation_sweeps(p: TrailerParams, speeds: np.ndarray, t_settle: float, window: float, dt: float,
                       seed_deg: float, down_start_deg: float, executor: str | Executor | None = None) -> dict:
    """Brute-force continuation in v, up and down (one chunk each: they run in parallel under Ray).

    Each speed starts from the previous speed's final state (s reset to 0, v set to the new
    speed) and runs ``t_settle`` seconds; the amplitude is max |phi| over the last ``window``.
    Where a branch had settled on the rectilinear motion (amplitude < seed) it is re-seeded with
    a ``seed_deg`` roll kick, else an unstable straight motion would never be left. The up-sweep
    starts from rectilinear motion + seed at the lowest speed, the down-sweep from a
    ``down_start_deg`` roll at the highest. A branch that rolls over restarts from the seed.
    Returns {"up": ..., "down": ...}, each with arrays ``amp``, ``lift`` and the list ``status``.
    """
    speeds = np.asarray(speeds, float)
    n = len(speeds)
    branches = [(np.arange(n), seed_deg), (np.arange(n)[::-1], down_start_deg)]
    up, down = run_chunked(_branch_chunk, branches, (p, speeds, t_settle, window, dt, seed_deg), 1, executor)
    return {"up": up, "down": down}


# ---------------------------------------------------------------------------------------------
# Fig. 7b / 7c: linear charts over (e, f)

def _rightmost_chunk(points: list[tuple[float, float]], p: TrailerParams, speeds: np.ndarray) -> list[float]:
    out = []
    for e, f in points:
        q = p.replace(e=e, f=f)
        out.append(max(analysis.rightmost_root(q, float(v)).real for v in speeds))
    return out


def _ef_points(es, fs) -> list[tuple[float, float]]:
    return [(float(e), float(f)) for f in fs for e in es]


def stability_chart(p: TrailerParams, es: np.ndarray, fs: np.ndarray, speeds: np.ndarray, chunk_size: int = 16,
                    executor: str | Executor | None = None) -> np.ndarray:
    """max over ``speeds`` of Re(rightmost root), on the grid (len(fs), len(es))."""
    rows = run_chunked(_rightmost_chunk, _ef_points(es, fs), (p, np.asarray(speeds, float)), chunk_size, executor)
    return np.array(rows).reshape(len(fs), len(es))


def _criticality_chunk(points: list[tuple[float, float]], p: TrailerParams, v_min: float, v_max: float,
                       resolution: float) -> list[tuple[int, float, float, float]]:
    out = []
    for e, f in points:
        q = p.replace(e=e, f=f)
        hps = analysis.hopf_points(q, v_min, v_max, resolution=resolution)
        if not hps:
            out.append((0, math.nan, math.nan, math.nan))
            continue
        crits = [analysis.criticality(q, h.v) for h in hps]
        c = crits[0]
        roll = (q.free_length - q.h) / q.b
        rho = roll / (2 * abs(c.q[2]))
        out.append((2 if any(x.subcritical for x in crits) else 1, c.v, c.omega * abs(c.l1) * rho**2 / abs(c.dre_dv),
                    c.l1))
    return out


def criticality_chart(p: TrailerParams, es: np.ndarray, fs: np.ndarray, v_min: float, v_max: float,
                      resolution: float, chunk_size: int = 8, executor: str | Executor | None = None) -> dict:
    """Over the (e, f) grid: the sense of the Hopf points of the rectilinear motion in [v_min, v_max].

    Returns arrays of shape (len(fs), len(es)): ``kind`` 0 no Hopf point, 1 all supercritical, 2 at
    least one subcritical; ``v_low`` the lowest Hopf speed; ``l1_low`` its first Lyapunov
    coefficient; ``liftoff_dv`` the normal-form distance in speed from the lowest Hopf point to the
    amplitude at which a wheel lifts statically, roll (L0 - h) / b: |dv| = omega |l1| rho^2 / |Re lambda'|
    with rho = roll / (2 |q_phi|) (an estimate: the continued branch lifts off at a smaller roll,
    7.8 vs 9.4 deg for Fig. 7a).
    """
    rows = run_chunked(_criticality_chunk, _ef_points(es, fs), (p, v_min, v_max, resolution), chunk_size, executor)
    shape = (len(fs), len(es))
    return dict(kind=np.array([r[0] for r in rows], int).reshape(shape),
                v_low=np.array([r[1] for r in rows]).reshape(shape),
                liftoff_dv=np.array([r[2] for r in rows]).reshape(shape),
                l1_low=np.array([r[3] for r in rows]).reshape(shape))


# ---------------------------------------------------------------------------------------------
# Fig. 2b: the suitcase's basin of attraction

def _basin_chunk(speeds: list[float], params, kwargs: dict[str, Any]) -> list[float]:
    from trailer_gym.suitcase.basin import critical_obstacle

    return [critical_obstacle(params, v, **kwargs) for v in speeds]


def suitcase_basin(params, speeds: Sequence[float], chunk_size: int = 4, executor: str | Executor | None = None,
                   **kwargs) -> np.ndarray:
    """``suitcase.basin_boundary`` split by speed: the largest survived d0 [m] at each speed
    (``kwargs``: tol, t_end, side, distance, max_iter of ``critical_obstacle``)."""
    values = np.asarray(speeds)
    if values.ndim != 1 or values.dtype.kind not in "fiu":
        raise TypeError(f"speeds must be a 1-d sequence of real numbers, got {speeds!r}")
    return np.array(run_chunked(_basin_chunk, [float(v) for v in values], (params, kwargs), chunk_size, executor))


def _survival_chunk(points: list[tuple[float, float]], params, kwargs: dict[str, Any]) -> list[bool]:
    from trailer_gym.suitcase.basin import survives

    return [survives(params, v, d, **kwargs) for v, d in points]


def suitcase_survival_grid(params, speeds: Sequence[float], d0s: Sequence[float], chunk_size: int = 16,
                           executor: str | Executor | None = None, **kwargs) -> np.ndarray:
    """Brute force over (v, d0): True where the suitcase survives; shape (len(speeds), len(d0s))
    (``kwargs``: t_end, side, distance of ``suitcase.basin.survives``)."""
    points = [(float(v), float(d)) for v in speeds for d in d0s]
    rows = run_chunked(_survival_chunk, points, (params, kwargs), chunk_size, executor)
    return np.array(rows, bool).reshape(len(speeds), len(d0s))
