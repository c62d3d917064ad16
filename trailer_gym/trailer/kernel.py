"""Batched trailer runs: fixed-step RK4 (paper §4) of the right-hand side ``trailer_gym.trailer.rhs``
(eqs. 2-9) with step control (located kinks, lift-off refinement, low-speed subdivision), run
statuses and records.

The state is ``STATE_NAMES`` (see ``trailer_gym.trailer.rhs``); the input is the towing acceleration
a = dv/dt, held constant over each step. Everything here is a pure function of arrays: params as
``TrailerParams.to_array()`` rows, road obstacles as ``Obstacle.to_array()`` rows. numba compiles
the hot loop.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from trailer_gym.trailer.params import PARAM_NAMES
# STATE_NAMES, N_STATE, rhs, params_tuple and obstacle_tuple are also used as kernel.X (envs, simulation, analysis)
from trailer_gym.trailer.rhs import (N_STATE, STATE_NAMES, kernel_inline, kernel_jit, obstacle_tuple,  # noqa: F401
                                     params_tuple, rhs, state_derivative, state_derivative_pair, strut_tops,
                                     wheel_loads)
from trailer_gym.trailer.road import BEFORE, BY_POSITION, KINK_TOL, road_kinks, road_segment

# Status codes per batch member (see ``STATUS_NAMES``); the first failure is latched. STOPPED: the
# towing speed reached zero (or the lowest speed the step can resolve, see ``_substeps``).
# HITCH_OVERTRAVEL: the lateral hitch travel u left the range in which its spring-damper stands in for
# the towing car (the model has lost its meaning there, though it stays finite).
STATUS_NAMES = ("ok", "rolled_over", "pitched_over", "jackknifed", "diverged", "stopped", "hitch_overtravel")
OK, ROLLED_OVER, PITCHED_OVER, JACKKNIFED, DIVERGED, STOPPED, HITCH_OVERTRAVEL = range(len(STATUS_NAMES))


@kernel_jit
def _status(x, limits, v_stop):
    """The status code of the end state x of a step (the first failing check, in this order)."""
    roll_limit, pitch_limit, yaw_limit, hitch_limit = limits
    if x[9] <= v_stop:  # v is integrated exactly (dv/dt = a held per step): it stays finite
        return STOPPED
    total = 0.0
    for i in range(N_STATE):
        total += x[i]
    if not math.isfinite(total):  # a NaN or inf anywhere makes the sum non-finite
        return DIVERGED
    if abs(x[2]) > roll_limit:
        return ROLLED_OVER
    if abs(x[1]) > pitch_limit:
        return PITCHED_OVER
    if abs(x[0]) > yaw_limit:
        return JACKKNIFED
    if abs(x[3]) > hitch_limit:
        return HITCH_OVERTRAVEL
    return OK


@kernel_inline
def _axpy(x, c, k):
    """x + c * k on 10-tuples."""
    return (x[0] + c * k[0], x[1] + c * k[1], x[2] + c * k[2], x[3] + c * k[3], x[4] + c * k[4],
            x[5] + c * k[5], x[6] + c * k[6], x[7] + c * k[7], x[8] + c * k[8], x[9] + c * k[9])


def _rk4_step_body(x, a, p, obstacle, segment, dt):
    """One classical RK4 step of the state tuple x: x + dt/6 (k1 + 2 k2 + 2 k3 + k4), summed in that
    order, with the road held on ``segment``; returns (new x, whether a wheel's contact was in
    transition or changed regime at the stages: the contact code of ``state_derivative``). The four
    stages are a loop so that the machine code holds one copy of the right-hand side."""
    h = 0.5 * dt
    xs = ks = x
    code0, touched = 0, False
    for stage in range(4):
        k, _, _, code = state_derivative(xs, a, p, obstacle, segment)
        if stage == 0:
            code0 = code
        touched = touched or code < 0 or code != code0
        if stage == 0:
            ks, xs = k, _axpy(x, h, k)
        elif stage == 1:
            ks, xs = _axpy(ks, 2.0, k), _axpy(x, h, k)
        elif stage == 2:
            ks, xs = _axpy(ks, 2.0, k), _axpy(x, dt, k)
        else:
            ks = _axpy(ks, 1.0, k)
    return _axpy(x, dt / 6.0, ks), touched


_rk4_step = kernel_inline(_rk4_step_body)  # the hot loop's copy
# one out-of-line copy serves the rare controlled steps: every inlined copy of the right-hand side
# costs compile time (several inlined copies took the cold compile from ~20 s to minutes)
_rk4_step_called = kernel_jit(_rk4_step_body)


@kernel_inline
def _rk4_step_pair(x, a, p, obstacle, y, b, q, obstacle_b, dt):
    """``_rk4_step`` of two trailers at once (``state_derivative_pair``), both read by position."""
    h = 0.5 * dt
    xs = ks = x
    ys = ls = y
    touched_x = touched_y = False
    code0_x = code0_y = 0
    for stage in range(4):
        k, l, code_x, code_y = state_derivative_pair(xs, a, p, obstacle, ys, b, q, obstacle_b)
        if stage == 0:
            code0_x, code0_y = code_x, code_y
        touched_x = touched_x or code_x < 0 or code_x != code0_x
        touched_y = touched_y or code_y < 0 or code_y != code0_y
        if stage == 0:
            ks, xs, ls, ys = k, _axpy(x, h, k), l, _axpy(y, h, l)
        elif stage == 1:
            ks, xs, ls, ys = _axpy(ks, 2.0, k), _axpy(x, h, k), _axpy(ls, 2.0, l), _axpy(y, h, l)
        elif stage == 2:
            ks, xs, ls, ys = _axpy(ks, 2.0, k), _axpy(x, dt, k), _axpy(ls, 2.0, l), _axpy(y, dt, l)
        else:
            ks, ls = _axpy(ks, 1.0, k), _axpy(ls, 1.0, l)
    return _axpy(x, dt / 6.0, ks), _axpy(y, dt / 6.0, ls), touched_x, touched_y


# ---------------------------------------------------------------------------------------- step control
# Three things make a plain fixed RK4 step wrong, and each is handled inside the step:
# - the obstacle contour's kinks (entry and exit slope jumps; through the damper of eq. 9 a load
#   jump): a step across one is first order, its error set by where the kink falls in the step.
#   The step is split at the time the wheel's read-out point crosses the kink, located on the
#   step fraction by the Illinois variant of regula falsi (the crossing is nearly linear in time),
#   and each piece sees one side of the profile only (``road_height``'s segment);
# - lift-off and landing: the smoothed steps H of eq. (9) switch a wheel's load within about a
#   millisecond (eps = 1 mm, eps_force = k eps). A step during which any RK4 stage finds one of them
#   in transition (``rhs.SMOOTHING_BAND``) is redone in BAND_SUBSTEPS equal pieces;
# - low speed: the tyre terms of eq. (8) grow as 1/v, and with them the RK4 stability limit shrinks
#   in proportion to v (analysis.rk4_stable_dt). Below ``v_resolved`` (the speed at which dt sits a
#   safety factor below that limit, computed by the caller) the step is cut into ceil(v_resolved / v)
#   equal substeps, capped at MAX_SUBSTEPS; below v_resolved / MAX_SUBSTEPS the run ends as STOPPED.
# Steps far from the obstacle, above v_resolved and with no transition are plain RK4 steps.
MAX_SUBSTEPS = 1000
BAND_SUBSTEPS = 8
MAX_KINKS_PER_STEP = 4  # entry and exit, in either direction
_LOCATE_ITERATIONS = 50


@kernel_inline
def _readout(x, p, wheel):
    """Ground-X of the strut top of ``wheel`` (where its road is read) and its ground-X speed."""
    xR, xdR, xL, xdL = strut_tops(math.sin(x[0]), math.cos(x[0]), math.sin(x[1]), math.cos(x[1]), math.sin(x[2]),
                              math.cos(x[2]), x[4], x[5], x[6], x[9], p[0], p[1])
    return (x[8] + xR, xdR) if wheel == 0 else (x[8] + xL, xdL)


@kernel_inline
def _near_obstacle(x, p, obstacle, dt):
    """Whether a kink of the obstacle can be crossed in a step of dt from x (conservative).

    Over a step the read-out point moves by at most about dt (|v| + (l + b) |omega|), taken here
    with a factor of two. The strut tops lie within sqrt(l^2 + b^2) < l + b of the hitch in ground
    X: only inside that reach is the read-out point itself computed."""
    if obstacle[0] < 0.0:
        return False
    arm = p[0] + p[1]
    travel = 2.0 * dt * (abs(x[9]) + arm * (abs(x[4]) + abs(x[5]) + abs(x[6])) + 1.0)
    # the contour's half-width 2 sqrt(r_w r0) is below r_w + r0: a window without the square root
    if abs(x[8] - obstacle[1]) >= arm + obstacle[2] + obstacle[3] + travel:
        return False
    entry, exit_ = road_kinks(obstacle)
    X, _ = _readout(x, p, int(obstacle[0]))
    return abs(X - entry) < travel or abs(X - exit_) < travel


@kernel_jit
def _kink_located_step(x, a, p, obstacle, dt):
    """One RK4 step of dt split at every kink that the obstacle wheel's read-out point crosses;
    returns (new x, whether a piece saw a smoothed step in transition)."""
    wheel = int(obstacle[0])
    X0, rate0 = _readout(x, p, wheel)
    segment = road_segment(X0, rate0, obstacle)
    remaining, touched = dt, False
    for _ in range(MAX_KINKS_PER_STEP):
        x1, t1 = _rk4_step_called(x, a, p, obstacle, segment, remaining)
        X1, rate1 = _readout(x1, p, wheel)
        direction = road_segment(X1, rate1, obstacle) - segment
        if direction == 0:
            return x1, touched or t1
        direction = 1 if direction > 0 else -1
        entry, exit_ = road_kinks(obstacle)
        kink = entry if (segment if direction > 0 else segment - 1) == BEFORE else exit_
        g0, g1 = (X0 - kink) * direction, (X1 - kink) * direction  # < 0 before the kink, > 0 past it
        if g1 <= 0.0:  # the step ends on the kink (within KINK_TOL): the next one starts past it
            return x1, touched or t1
        lo, hi, theta, xk, tk = 0.0, 1.0, 0.0, x, False
        if g0 < 0.0:
            side = 0
            for _ in range(_LOCATE_ITERATIONS):
                theta = hi - g1 * (hi - lo) / (g1 - g0)
                xk, tk = _rk4_step_called(x, a, p, obstacle, segment, theta * remaining)
                g = (_readout(xk, p, wheel)[0] - kink) * direction
                if abs(g) <= 0.25 * KINK_TOL or (hi - lo) * remaining < 1e-15:
                    break
                if g > 0.0:  # Illinois: halve the weight of an end point kept twice
                    hi, g1 = theta, g
                    if side == 1:
                        g0 *= 0.5
                    side = 1
                else:
                    lo, g0 = theta, g
                    if side == -1:
                        g1 *= 0.5
                    side = -1
        x, remaining, segment, touched = xk, remaining * (1.0 - theta), segment + direction, touched or tk
        if remaining <= 1e-15 * dt:
            return x, touched
        X0, rate0 = _readout(x, p, wheel)
    x, t1 = _rk4_step_called(x, a, p, obstacle, segment, remaining)
    return x, touched or t1


@kernel_inline
def _piece(x, a, p, obstacle, h):
    """One RK4 step of h, split at kinks near the obstacle: (new x, transition seen)."""
    if _near_obstacle(x, p, obstacle, h):
        return _kink_located_step(x, a, p, obstacle, h)
    return _rk4_step_called(x, a, p, obstacle, BY_POSITION, h)


@kernel_inline
def _resolved_step(x, a, p, obstacle, h):
    """``_piece``, redone in BAND_SUBSTEPS pieces when a smoothed step was in transition."""
    x1, touched = _piece(x, a, p, obstacle, h)
    if not touched:
        return x1
    hs = h / BAND_SUBSTEPS
    for _ in range(BAND_SUBSTEPS):
        x, _ = _piece(x, a, p, obstacle, hs)
    return x


@kernel_inline
def _substeps(v, v_resolved):
    """RK4 substeps that keep a step resolved at speed v (see the step-control note above)."""
    if v >= v_resolved:
        return 1
    return MAX_SUBSTEPS if v * MAX_SUBSTEPS <= v_resolved else int(math.ceil(v_resolved / v))


@kernel_jit
def _controlled_step(x, a, p, obstacle, dt, v_resolved):
    """One step of dt: subdivided at low speed, split at the obstacle's kinks, refined through
    lift-off and landing."""
    n = _substeps(x[9], v_resolved)
    h = dt / n
    for _ in range(n):
        x = _resolved_step(x, a, p, obstacle, h)
    return x


@kernel_inline
def _plain(x, p, obstacle, dt, v_resolved):
    """Whether a plain RK4 step may do here: fast enough and no kink within reach (a transition of
    eq. 9's smoothing is only seen by the step itself)."""
    return x[9] >= v_resolved and not _near_obstacle(x, p, obstacle, dt)


# ---------------------------------------------------------------------------------------- runs
@kernel_inline
def _accel_at(accel, step):
    """The towing acceleration of ``step``: a per-step path, or one value held throughout."""
    return accel[step] if accel.shape[0] > 1 else accel[0]


@kernel_jit
def _record(rec_x, rec_loads, r, xt, p, obstacle):
    """Row r of the records: the state and its wheel loads."""
    for i in range(N_STATE):
        rec_x[r, i] = xt[i]
    rec_loads[r, 0], rec_loads[r, 1] = wheel_loads(xt, p, obstacle)


@kernel_jit
def _run(x, accel, p, obstacle, dt, step0, n_steps, limits, v_resolved, record_every, rec_x, rec_loads):
    """Steps step0 .. n_steps - 1 of the state tuple x; returns (x, status, steps taken in all),
    stopping at the first step whose end state fails (``_status``). With record_every > 0, row
    ceil(k / record_every) of rec_x / rec_loads receives the state after step k whenever k is a
    multiple of record_every or the last step."""
    v_stop = v_resolved / MAX_SUBSTEPS
    for step in range(step0, n_steps):
        a = _accel_at(accel, step)
        touched = True
        if _plain(x, p, obstacle, dt, v_resolved):
            xn, touched = _rk4_step(x, a, p, obstacle, BY_POSITION, dt)
        x = _controlled_step(x, a, p, obstacle, dt, v_resolved) if touched else xn
        status = _status(x, limits, v_stop)
        if status != OK:
            return x, status, step + 1
        if record_every > 0 and ((step + 1) % record_every == 0 or step + 1 == n_steps):
            _record(rec_x, rec_loads, (step + record_every) // record_every, x, p, obstacle)
    return x, OK, n_steps


@kernel_jit
def _load_state(x, p):
    """The state row x as a tuple (rigid hitch: u = u_d = 0, also in x)."""
    if math.isinf(p[8]):  # rigid hitch: u stays exactly 0
        x[3] = x[7] = 0.0
    return (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9])


@kernel_jit
def _store_state(x, xt, status, p, obstacle, loads):
    """x = xt; where status is OK, ``loads`` receives the wheel loads at that state."""
    for i in range(N_STATE):
        x[i] = xt[i]
    if status == OK:
        loads[0], loads[1] = wheel_loads(xt, p, obstacle)


@kernel_jit
def advance_member(x, accel, p, obstacle, dt, n_steps, limits, v_resolved, loads, record_every, rec_x, rec_loads):
    """Advance one trailer n_steps controlled RK4 steps in place; returns (status code, steps taken).

    x: its state row; accel: a per-step path (n_steps,) or one value (1,); p, obstacle: tuples
    (``params_tuple``, ``obstacle_tuple``); limits: (roll, pitch, yaw [rad], hitch travel [m]); v_resolved [m/s]: see
    the step-control note. Stops at the first step whose end state fails and leaves x there;
    ``loads`` receives the wheel loads at the final state. With record_every > 0, rec_x (rows >=
    1 + ceil(n_steps / record_every), 10) and rec_loads receive row 0 = the start and then every
    record_every-th step (``_run``); rows after a failure are left unwritten.
    """
    xt = _load_state(x, p)
    if record_every > 0:
        _record(rec_x, rec_loads, 0, xt, p, obstacle)
    xt, status, taken = _run(xt, accel, p, obstacle, dt, 0, n_steps, limits, v_resolved, record_every, rec_x,
                             rec_loads)
    _store_state(x, xt, status, p, obstacle, loads)
    return status, taken


@kernel_jit
def _advance_pair(x, y, accel_x, accel_y, p, q, obstacle_x, obstacle_y, dt, n_steps, limits, v_res_x, v_res_y,
                  loads_x, loads_y, record_every, rec_x, rec_y, rec_loads_x, rec_loads_y):
    """``advance_member`` of two trailers, their plain steps taken together (``_rk4_step_pair``)
    while both are OK; a controlled step is taken alone; the survivor of a failure continues alone.
    Same operations per trailer as ``advance_member``: results are bit-identical."""
    stop_x, stop_y = v_res_x / MAX_SUBSTEPS, v_res_y / MAX_SUBSTEPS
    xt, yt = _load_state(x, p), _load_state(y, q)
    if record_every > 0:
        _record(rec_x, rec_loads_x, 0, xt, p, obstacle_x)
        _record(rec_y, rec_loads_y, 0, yt, q, obstacle_y)
    sx = sy = OK
    step = 0
    while step < n_steps and sx == OK and sy == OK:
        a, b = _accel_at(accel_x, step), _accel_at(accel_y, step)
        touched_x = touched_y = True
        if _plain(xt, p, obstacle_x, dt, v_res_x) and _plain(yt, q, obstacle_y, dt, v_res_y):
            xn, yn, touched_x, touched_y = _rk4_step_pair(xt, a, p, obstacle_x, yt, b, q, obstacle_y, dt)
        xt = _controlled_step(xt, a, p, obstacle_x, dt, v_res_x) if touched_x else xn
        yt = _controlled_step(yt, b, q, obstacle_y, dt, v_res_y) if touched_y else yn
        step += 1
        sx, sy = _status(xt, limits, stop_x), _status(yt, limits, stop_y)
        if record_every > 0 and (step % record_every == 0 or step == n_steps):
            r = (step + record_every - 1) // record_every
            if sx == OK:
                _record(rec_x, rec_loads_x, r, xt, p, obstacle_x)
            if sy == OK:
                _record(rec_y, rec_loads_y, r, yt, q, obstacle_y)
    nx = ny = step
    if sx == OK:
        xt, sx, nx = _run(xt, accel_x, p, obstacle_x, dt, step, n_steps, limits, v_res_x, record_every, rec_x,
                          rec_loads_x)
    if sy == OK:
        yt, sy, ny = _run(yt, accel_y, q, obstacle_y, dt, step, n_steps, limits, v_res_y, record_every, rec_y,
                          rec_loads_y)
    _store_state(x, xt, sx, p, obstacle_x, loads_x)
    _store_state(y, yt, sy, q, obstacle_y, loads_y)
    return sx, nx, sy, ny


def _make_advance(parallel: bool):
    @numba.njit(cache=True, parallel=parallel, error_model="numpy")
    def advance(x, accel, p, obstacle, dt, n_steps, limits, v_resolved, loads, status, steps, record_every, rec_x,
                rec_loads):
        # members are stepped in pairs (j, j + 1) whose independent chains of library calls overlap
        n = x.shape[0]
        for i in numba.prange((n + 1) // 2):
            j = 2 * i
            if j + 1 < n and status[j] == OK and status[j + 1] == OK:
                status[j], steps[j], status[j + 1], steps[j + 1] = _advance_pair(
                    x[j], x[j + 1], accel[j], accel[j + 1], params_tuple(p[j]), params_tuple(p[j + 1]),
                    obstacle_tuple(obstacle[j]), obstacle_tuple(obstacle[j + 1]), dt, n_steps, limits,
                    v_resolved[j], v_resolved[j + 1], loads[j], loads[j + 1], record_every, rec_x[j], rec_x[j + 1],
                    rec_loads[j], rec_loads[j + 1])
                continue
            for jj in range(j, min(j + 2, n)):
                if status[jj] != OK:
                    steps[jj] = 0
                    continue
                status[jj], steps[jj] = advance_member(
                    x[jj], accel[jj], params_tuple(p[jj]), obstacle_tuple(obstacle[jj]), dt, n_steps, limits,
                    v_resolved[jj], loads[jj], record_every, rec_x[jj], rec_loads[jj])

    return advance


_advance_serial = _make_advance(False)
_advance_parallel = _make_advance(True)
PARALLEL_THRESHOLD = 32  # below this batch size the threads cost more than they save (and suffer most on a busy machine)


def advance(x, accel, params, obstacles, dt, n_steps, roll_limit, pitch_limit, yaw_limit, loads, status, steps,
            v_resolved=None, record_every=0, records=None, hitch_limit=math.inf):
    """Advance every live member of the batch by ``n_steps`` controlled RK4 steps, in place (the kernel).

    x (n, 10), accel (n,) held over the call or (n, n_steps) per step, params (n, 20), obstacles
    (n, 4), loads (n, 2), status (n,) int8, steps (n,) int64 receives the steps each member took
    (fewer where it failed on the way), v_resolved (n,) [m/s] (None: no low-speed subdivision; only
    v <= 0 stops a member). With record_every > 0, ``records`` = (rec_x (n, R, 10), rec_loads (n, R, 2)),
    R >= 1 + ceil(n_steps / record_every), receives the start and every record_every-th state
    (``advance_member``). Members whose status is not OK are left untouched. This is the one hot
    loop: the envs, ``simulate`` and ``step`` call it.
    """
    n = x.shape[0]
    accel = np.asarray(accel, dtype=np.float64)
    accel = accel[:, None] if accel.ndim == 1 else accel
    v_resolved = np.zeros(n) if v_resolved is None else v_resolved
    rec_x, rec_loads = records if record_every > 0 else (np.empty((n, 0, N_STATE)), np.empty((n, 0, 2)))
    kernel = _advance_parallel if n >= PARALLEL_THRESHOLD else _advance_serial
    kernel(x, readonly(accel), readonly(params), readonly(obstacles), float(dt), int(n_steps),
           (float(roll_limit), float(pitch_limit), float(yaw_limit), float(hitch_limit)), readonly(np.asarray(v_resolved, dtype=np.float64)),
           loads, status, steps, int(record_every), rec_x, rec_loads)


def readonly(a: np.ndarray) -> np.ndarray:
    """A read-only view (no copy). The parallel kernels are passed their inputs this way: with
    writable inputs numba's prange loops here ran no faster on 2 threads than on one (measured
    1700x vs 3300x real time aggregate), presumably for possible aliasing with the outputs."""
    return np.broadcast_to(a, a.shape)


def step(x, accel, params, obstacles, dt, n_steps=1, roll_limit=math.pi / 3, pitch_limit=math.pi / 3,
         yaw_limit=math.pi / 2, v_resolved=None, hitch_limit=math.inf):
    """Pure batched step: returns (new x, wheel loads, status, steps taken); inputs are not modified.

    ``v_resolved`` (scalar or (n,)) [m/s]: below it steps are subdivided (see ``advance``); None: never.
    """
    x = np.array(x, dtype=np.float64, ndmin=2)
    n = x.shape[0]
    accel = np.ascontiguousarray(np.broadcast_to(np.asarray(accel, dtype=np.float64), (n,)))
    params = np.ascontiguousarray(np.broadcast_to(params, (n, len(PARAM_NAMES))), dtype=np.float64)
    obstacles = np.ascontiguousarray(np.broadcast_to(obstacles, (n, 4)), dtype=np.float64)
    v_res = None if v_resolved is None else np.ascontiguousarray(np.broadcast_to(np.asarray(v_resolved, float), (n,)))
    loads, status, steps = np.empty((n, 2)), np.zeros(n, dtype=np.int8), np.zeros(n, dtype=np.int64)
    advance(x, accel, params, obstacles, dt, n_steps, roll_limit, pitch_limit, yaw_limit, loads, status, steps,
            v_resolved=v_res, hitch_limit=hitch_limit)
    return x, loads, status, steps
