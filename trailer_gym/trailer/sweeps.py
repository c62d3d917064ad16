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

``trailer_gym.suitcase.basin`` cuts the suitcase's basin (Fig. 2b) with ``run_chunked`` too.
The second half of this module gives the numbers behind the trailer figures (``trailer_gym.figures``
draws them): their scenarios (``FIG6``, ``FIG7A``, ``FIG7B``, ``FIG7C``) and one function or result
class per figure, without matplotlib.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from trailer_gym.trailer import analysis
from trailer_gym.common.executors import Executor, SweepError, serial  # noqa: F401 (SweepError: part of this API)
from trailer_gym.common.validation import instance, integer, real
from trailer_gym.trailer.hopf import require_4dof
from trailer_gym.trailer.linear import MAX_GRID, check_speed_scan
from trailer_gym.trailer.params import MAX_SPEED, TrailerParams
from trailer_gym.trailer.simulation import (MAX_RECORDS, SimulationResult, step_count, default_record_every,
                                            initial_state, simulate, simulate_batch)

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
# the arguments of the sweeps, checked before any chunk runs (a bad one would else fail every chunk
# after the others ran, or surface as an error about an empty array)

def _values(name: str, values, low: float | None = None, high: float | None = None, low_open: bool = False,
            unit: str = "") -> np.ndarray:
    """``values`` as a non-empty 1-D float array of finite numbers in the range, or TypeError / ValueError."""
    raw = np.asarray(values) if not isinstance(values, (str, bytes)) else np.asarray(None)
    if raw.dtype.kind not in "iuf":  # strings, bools, None, ragged or mixed objects
        raise TypeError(f"{name} must be a non-empty 1-D sequence of numbers{' [' + unit + ']' if unit else ''}, "
                        f"got {values!r}")
    arr = raw.astype(np.float64)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D sequence of numbers, got shape {arr.shape}")
    for x in (arr.min(), arr.max(), *arr[~np.isfinite(arr)][:1]):  # the extremes, and a NaN wherever it is
        real(f"{name} (each value)", float(x), low, high, low_open=low_open, unit=unit)
    return arr


def _check_runs(t_settle: float, window: float, dt: float, runs_per_call: int) -> tuple[float, float, float]:
    """(t_settle, window, dt) of kicked runs as floats, or TypeError / ValueError naming the argument:
    0 < dt <= t_settle within simulation.MAX_STEPS steps, 0 < window <= t_settle, and the records of
    ``runs_per_call`` runs within simulation.MAX_RECORDS."""
    t_settle = real("t_settle", t_settle, 0.0, low_open=True, unit="s")
    dt = real("dt", dt, 0.0, t_settle, low_open=True, unit="s (at most t_settle)")
    n_steps = step_count(t_settle, dt, "t_settle")
    window = real("window", window, 0.0, t_settle, low_open=True, unit="s (the tail of t_settle measured)")
    n_rec = 1 + -(-n_steps // min(default_record_every(dt), n_steps))
    if runs_per_call * n_rec > MAX_RECORDS:
        raise ValueError(f"chunk_size: {runs_per_call} runs per call x {n_rec} records exceed MAX_RECORDS = "
                         f"{MAX_RECORDS:.0e} (simulation.py); pass chunk_size <= {MAX_RECORDS // n_rec} or shorten "
                         f"t_settle = {t_settle} s")
    return t_settle, window, dt


def _roll_deg(name: str, value) -> float:
    return real(name, value, -90.0, 90.0, low_open=True, high_open=True,
                unit="deg (|roll| < 90: the strut singularity)")


def _check_ef(p: TrailerParams, es, fs) -> tuple[np.ndarray, np.ndarray]:
    """es, fs as arrays whose every (e, f) makes a valid ``p.replace(e=e, f=f)`` (their ranges are
    intervals, so the two extreme corners decide)."""
    es, fs = _values("es", es, unit="m"), _values("fs", fs, unit="m")
    for e, f in ((es.min(), fs.min()), (es.max(), fs.max())):
        p.replace(e=float(e), f=float(f))  # ValueError naming TrailerParams.e or .f
    return es, fs


# ---------------------------------------------------------------------------------------------
# trailer: kicked rectilinear motion, steady amplitude

def wheel_lifted(res: SimulationResult, static_load: float) -> np.ndarray:
    """Per record and wheel (right, left): the load is below 1 % of the static one, i.e. the wheel is off."""
    return res.wheel_loads < 0.01 * static_load


def steady_amplitude(res: SimulationResult, window: float, static_load: float) -> tuple[float, bool]:
    """(max |phi| [deg] over the last ``window`` seconds, whether a wheel lifted off in it)."""
    tail = res.t > res.t[-1] - window
    amp = float(np.degrees(np.abs(res.q[tail, 2]).max()))
    lift = bool(wheel_lifted(res, static_load)[tail].any())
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
    Arguments are checked before any chunk runs (``_check_runs``): 0 < dt <= t_settle, 0 < window <=
    t_settle, speeds in (0, MAX_SPEED], |phi0_deg| < 90.
    """
    instance("p", p, TrailerParams)
    names = (x_name, y_name)
    for name in names:
        if not isinstance(name, str) or (name != "v" and name not in TrailerParams.__dataclass_fields__):
            raise ValueError(f"chart axis {name!r} is neither 'v' nor a TrailerParams field")
    if x_name == y_name:
        raise ValueError(f"x_name and y_name must differ, got {x_name!r} twice")
    xs, ys = (_values(f"{axis} ({name})", values, *((0.0, MAX_SPEED, True, "m/s") if name == "v" else ()))
              for axis, name, values in (("xs", x_name, xs), ("ys", y_name, ys)))
    speed = real("speed", speed, 0.0, MAX_SPEED, low_open=True, unit="m/s (MAX_SPEED)")
    phi0_deg = _roll_deg("phi0_deg", phi0_deg)
    chunk_size = integer("chunk_size", chunk_size, 1)
    t_settle, window, dt = _check_runs(t_settle, window, dt, min(chunk_size, len(xs) * len(ys)))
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
    instance("p", p, TrailerParams)
    speeds = _values("speeds", speeds, 0.0, MAX_SPEED, low_open=True, unit="m/s")
    phi0_deg = _values("phi0_deg", phi0_deg, -90.0, 90.0, unit="deg")
    chunk_size = integer("chunk_size", chunk_size, 1)
    t_settle, window, dt = _check_runs(t_settle, window, dt, min(chunk_size, len(speeds) * len(phi0_deg)))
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
    instance("p", p, TrailerParams)
    speeds = _values("speeds", speeds, 0.0, MAX_SPEED, low_open=True, unit="m/s")
    t_settle, window, dt = _check_runs(t_settle, window, dt, 1)
    seed_deg, down_start_deg = _roll_deg("seed_deg", seed_deg), _roll_deg("down_start_deg", down_start_deg)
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
    instance("p", p, TrailerParams)
    es, fs = _check_ef(p, es, fs)
    speeds = _values("speeds", speeds, 0.0, MAX_SPEED, low_open=True, unit="m/s")
    rows = run_chunked(_rightmost_chunk, _ef_points(es, fs), (p, speeds), chunk_size, executor)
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
        rho = static_liftoff_roll(q) / (2 * abs(c.q[2]))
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
    require_4dof(p)
    es, fs = _check_ef(p, es, fs)
    v_min, v_max, resolution = check_speed_scan(v_min, v_max, resolution)
    rows = run_chunked(_criticality_chunk, _ef_points(es, fs), (p, v_min, v_max, resolution), chunk_size, executor)
    shape = (len(fs), len(es))
    return dict(kind=np.array([r[0] for r in rows], int).reshape(shape),
                v_low=np.array([r[1] for r in rows]).reshape(shape),
                liftoff_dv=np.array([r[2] for r in rows]).reshape(shape),
                l1_low=np.array([r[3] for r in rows]).reshape(shape))


# ---------------------------------------------------------------------------------------------
# The numbers of the trailer figures (Horvath & Takacs 2020, Figs. 5-7; trailer_gym.figures draws them)

# Fig. 6: rigid hitch (3 DoF), k = 75 kN/m as in the paper; small c (docs/model.md#reference-values: the dynamic
# instability of eqs. 17-18 is gone for c > ~450 N s/m). c = 0 itself leaves the pitch mode
# undamped: over minutes energy drains into pitch and the rocking dies, so a little damping is used.
FIG6 = dict(k=75000.0, k1=math.inf, c=100.0, speed=15.0, phi0_deg=6.0, t_end=60.0, dt=1e-3)

# Fig. 7a: 4 DoF with the paper's k = 75 kN/m, everything else the Fig. 5 defaults (c = 6000 N s/m).
FIG7A = dict(k=75000.0, v_min=4.0, v_max=48.0, dv=0.5, t_settle=150.0, window=10.0, dt=2e-3,
             seed_deg=0.5, down_start_deg=20.0, fresh_deg=(1.0, 12.0, 24.0, 26.0))

# Fig. 7b: the (e, f) plane at the Fig. 5 defaults, max Re over 1-40 m/s; Fig. 7c: the same plane, Hopf points
# searched over 1-60 m/s, lift-off "near" the lowest Hopf point within liftoff_dv [m/s].
FIG7B = dict(e_min=-0.5, e_max=2.5, f_min=-0.3, f_max=2.0, v_min=1.0, v_max=40.0)
FIG7C = dict(FIG7B, v_max=60.0, liftoff_dv=1.0)


def static_liftoff_roll(p: TrailerParams) -> float:
    """The roll angle [rad] at which a wheel unloads statically, (L0 - h) / b."""
    return (p.free_length - p.h) / p.b


def largest_real_root(p: TrailerParams, v: float, coords: Sequence[str] | None = None) -> float:
    """Largest purely real characteristic root (the divergence root; -inf if there is none)."""
    roots = analysis.characteristic_roots(p, v, coords)
    scale = 1e-9 * max(1.0, float(np.abs(roots).max()))
    real = roots.real[np.abs(roots.imag) <= scale]
    return float(real.max()) if real.size else -math.inf


@dataclass(frozen=True)
class StiffnessScan:
    """Fig. 5a: Re of the rightmost root over the suspension stiffness ``k`` [N/m], rigid hitch, speed ``v``.

    ``undamped``: c = 0, yaw-roll subsystem (psi, phi) (the undamped pitch roots sit on Re = 0);
    ``undamped_real``: its largest real (divergence) root, -inf where there is none; ``damped``:
    c = 6000 N s/m, all of (psi, theta, phi). ``critical``: (k_cr, k_cr1, k_cr2) of eqs. (14), (17), (18).
    """

    params: TrailerParams
    v: float
    k: np.ndarray
    critical: tuple[float, float, float]
    undamped: np.ndarray
    undamped_real: np.ndarray
    damped: np.ndarray


def stiffness_scan(n_k: int, v: float = 20.0) -> StiffnessScan:
    """Fig. 5a on ``n_k`` log-spaced k in [1e3, 2e5] N/m plus points 0.1 % either side of k_cr1 and k_cr2."""
    n_k = integer("n_k", n_k, 2, MAX_GRID)
    base = TrailerParams().replace(k1=math.inf)
    k_cr, k_cr1, k_cr2 = analysis.critical_stiffnesses(base)
    ks = np.geomspace(1e3, 2e5, n_k)
    ks = np.unique(np.concatenate([ks, [k_cr1 * 0.999, k_cr1 * 1.001, k_cr2 * 0.999, k_cr2 * 1.001]]))
    lateral = ("psi", "phi")
    undamped = [base.replace(k=k, c=0.0) for k in ks]
    return StiffnessScan(base, v, ks, (k_cr, k_cr1, k_cr2),
                         np.array([analysis.rightmost_root(q, v, lateral).real for q in undamped]),
                         np.array([largest_real_root(q, v, lateral) for q in undamped]),
                         np.array([analysis.rightmost_root(base.replace(k=k, c=6000.0), v).real for k in ks]))


@dataclass(frozen=True)
class SpeedScan:
    """Re of the rightmost root at the speeds ``v`` [m/s] and the linearly unstable windows (Figs. 5b, 7a)."""

    v: np.ndarray
    rightmost: np.ndarray
    unstable: list[tuple[float, float]]


def speed_scan(p: TrailerParams, v_min: float, v_max: float, n: int) -> SpeedScan:
    """``n`` speeds in [v_min, v_max]; the windows from ``analysis.unstable_speed_range`` over the same range."""
    n = integer("n", n, 2, MAX_GRID)
    v_min = real("v_min", v_min, 0.0, MAX_SPEED, low_open=True, high_open=True, unit="m/s (MAX_SPEED)")
    v_max = real("v_max", v_max, v_min, MAX_SPEED, low_open=True, unit="m/s (above v_min, at most MAX_SPEED)")
    vs = np.linspace(v_min, v_max, n)
    return SpeedScan(vs, np.array([analysis.rightmost_root(p, v).real for v in vs]),
                     analysis.unstable_speed_range(p, v_min, v_max))


def fig6_params() -> TrailerParams:
    return TrailerParams().replace(k=FIG6["k"], k1=FIG6["k1"], c=FIG6["c"])


@dataclass(frozen=True)
class RockingRun:
    """Fig. 6: the run, the rightmost root at its speed, the first wheel lift-off [s] (None if none)
    and max |phi| [deg] over the last 10 s."""

    params: TrailerParams
    result: SimulationResult
    rightmost_root: complex
    first_liftoff: float | None
    final_amplitude_deg: float


def fig6_rocking_run() -> RockingRun:
    """The ``FIG6`` scenario: from rest with a roll of ``phi0_deg`` at constant speed."""
    p, v = fig6_params(), FIG6["speed"]
    res = simulate(p, FIG6["t_end"], dt=FIG6["dt"], x0=initial_state(v, phi=math.radians(FIG6["phi0_deg"])), speed=v)
    lifted = wheel_lifted(res, p.static_wheel_load)
    first = res.t[np.argmax(lifted.any(axis=1))] if lifted.any() else None
    return RockingRun(p, res, analysis.rightmost_root(p, v), first, steady_amplitude(res, 10.0, p.static_wheel_load)[0])


def fig7a_params() -> TrailerParams:
    return TrailerParams().replace(k=FIG7A["k"])


@dataclass(frozen=True)
class BruteForceDiagram:
    """Fig. 7a's brute force at ``speeds``: ``sweeps`` as ``bifurcation_sweeps`` returns them,
    ``fresh`` the rows (v, phi0_deg, status, amp, lift) of ``fresh_starts``."""

    params: TrailerParams
    speeds: np.ndarray
    sweeps: dict
    fresh: list[tuple]


def fig7a_brute_force(dv: float, t_settle: float, window: float, fresh_deg: Sequence[float],
                      executor: str | Executor | None = None) -> BruteForceDiagram:
    """Speeds ``FIG7A`` v_min..v_max in steps of ``dv``: the up/down sweeps and fresh starts from ``fresh_deg``."""
    p = fig7a_params()
    speeds = np.arange(FIG7A["v_min"], FIG7A["v_max"] + 1e-9, dv)
    dt = FIG7A["dt"]
    sweeps = bifurcation_sweeps(p, speeds, t_settle, window, dt, FIG7A["seed_deg"], FIG7A["down_start_deg"],
                                executor=executor)
    return BruteForceDiagram(p, speeds, sweeps, fresh_starts(p, speeds, fresh_deg, t_settle, window, dt,
                                                             executor=executor))


def continued_branches(p: TrailerParams, steps_per_period: int, ds_max: float) -> list[analysis.PeriodicBranch]:
    """The limit-cycle branches of ``p`` from its Hopf points in Fig. 7a's speed range.

    The branch from the lowest Hopf point is followed past wheel lift-off towards the highest one;
    if it does not get there, the branch of the highest Hopf point is added (down to lift-off).
    """
    hps = analysis.hopf_points(p, FIG7A["v_min"], FIG7A["v_max"])
    if not hps:
        return []
    lo, hi = hps[0], hps[-1]
    first = analysis.periodic_orbits(p, lo.v, hi.v, stop_at_liftoff=False, steps_per_period=steps_per_period,
                                     ds_max=ds_max, max_steps=300, max_roll_deg=40.0)
    branches = [first]
    if len(hps) > 1 and not first.stop_reason.startswith("reached the Hopf"):
        branches.append(analysis.periodic_orbits(p, hi.v, lo.v, ds_max=ds_max, max_steps=150))
    return branches


def largest_nontrivial_multipliers(branch: analysis.PeriodicBranch) -> np.ndarray:
    """Per orbit of the branch: the largest |Floquet multiplier| other than the trivial one (the one nearest 1)."""
    return np.array([max(abs(mu) for j, mu in enumerate(pt.multipliers) if j != int(np.argmin(np.abs(pt.multipliers - 1))))
                     for pt in branch.points])


def normal_form_roll(h: analysis.HopfCriticality, span: float = 0.6, n: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """(v, roll amplitude [deg]) of the normal form's cycles over ``span`` m/s from the Hopf point, on the side where they exist."""
    vs = np.linspace(h.v, h.v + span * math.copysign(1, -h.l1 * h.dre_dv * h.omega), n)
    return vs, np.array([math.degrees(h.amplitude(v)[2]) for v in vs])


def hopf_criticalities(p: TrailerParams, v_min: float, v_max: float) -> list[analysis.HopfCriticality]:
    """The criticality (first Lyapunov coefficient, sense) of every Hopf point in [v_min, v_max]."""
    return [analysis.criticality(p, hp.v) for hp in analysis.hopf_points(p, v_min, v_max)]


def ef_plane(n_e: int, n_f: int) -> tuple[np.ndarray, np.ndarray]:
    """The (e, f) grid [m] of Figs. 7b and 7c: ``n_e`` x ``n_f`` evenly spaced points over ``FIG7B``'s ranges."""
    return np.linspace(FIG7B["e_min"], FIG7B["e_max"], n_e), np.linspace(FIG7B["f_min"], FIG7B["f_max"], n_f)
