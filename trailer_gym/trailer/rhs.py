"""Right-hand side of the trailer model: the force laws of eqs. (7)-(9), the contact regime and the
generalized accelerations of eq. (2), on the generated equations of motion.

State (``STATE_NAMES``, leading batch axis)::

    x = [psi, theta, phi, u, psi_d, theta_d, phi_d, u_d, s, v]

with s the travel of the hitch A along X (where the road profile is read) and v = ds/dt the
towing speed; the input is the towing acceleration a = dv/dt. For a rigid hitch (k1 = inf) the
3-DoF equations are used and u = u_d = 0 stay exactly zero.

Everything here is a pure function of scalars and tuples: params as ``TrailerParams.to_array()``
rows, road obstacles as ``Obstacle.to_array()`` rows. The generated modules give the kinematics;
the force laws are evaluated here on those numbers. ``trailer_gym.trailer.kernel`` integrates it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from trailer_gym.trailer.params import PARAM_NAMES, static_free_length
from trailer_gym.trailer._generated import trailer_3dof as _g3
from trailer_gym.trailer._generated import trailer_4dof as _g4
from trailer_gym.trailer.road import BY_POSITION, road_height

STATE_NAMES = ("psi", "theta", "phi", "u", "psi_d", "theta_d", "phi_d", "u_d", "s", "v")
N_STATE = len(STATE_NAMES)

_KERNEL_PARAMS = ("l", "b", "e", "f", "h", "m", "k", "c", "k1", "c1", "B", "C", "D", "E",
                  "theta_x", "theta_y", "theta_z", "g", "eps", "eps_force")  # unpacked by position in the kernel
if PARAM_NAMES != _KERNEL_PARAMS or any(g.EOM_TERMS_ARGS[-10:] != _KERNEL_PARAMS[:6] + _KERNEL_PARAMS[14:18] for g in (_g3, _g4)):
    raise ImportError("generated trailer modules do not match the parameter order; regenerate them")

kernel_jit = numba.njit(cache=True, error_model="numpy")
# The right-hand side is inlined into the RK4 stage loop at numba-IR level: no calls that pass ~50
# values through memory, and LLVM hoists what depends on the parameters alone out of the step loop.
# Inlining changes no floating-point operation: results are bit-identical.
kernel_inline = numba.njit(cache=True, error_model="numpy", inline="always")
# the generated terms stay out-of-line: inlining them too gains ~6 % but triples the cold compile (~43 s)
_eom4, _eom3 = kernel_jit(_g4.eom_terms), kernel_jit(_g3.eom_terms)
strut_tops = kernel_inline(_g4.strut_tops)  # ground-X of the strut tops (where the road is read) and their rates
_free_length = kernel_inline(static_free_length)


@kernel_inline
def _smooth_step(x, width):
    """H(x) = (1 + tanh(x / width)) / 2 of eq. (9); beyond |x| = 20 width tanh is +-1 in double."""
    r = x / width
    if r > 20.0:
        return 1.0
    if r < -20.0:
        return 0.0
    return 0.5 * (1.0 + math.tanh(r))


SMOOTHING_BAND = 4.0  # |x| / width below which H of eq. (9) is in transition (beyond it within 3.4e-4 of 0 or 1)
_H_BAND = 0.5 * (1.0 - math.tanh(SMOOTHING_BAND))  # H at -SMOOTHING_BAND widths: 3.35e-4


@kernel_inline
def _suspension_force(compression, d_rate, k, c, eps, eps_force):
    """Eq. (9): F = (k (L0 - d) - c d_rate) H(L0 - d) H(k (L0 - d) - c d_rate), with
    (v_T - v_R) . e_z = -d_rate. It is also the vertical tyre load F_z of eq. (7).

    Also returns the wheel's contact regime: 1 loaded (both steps 1), 0 off (a step 0, F = 0), -1 in
    transition (lift-off or landing under way). Where it is in transition, or changes within a step,
    the force changes within about a millisecond and the kernel refines the step (its step-control note).
    """
    spring = k * compression - c * d_rate
    h_length, h_force = _smooth_step(compression, eps), _smooth_step(spring, eps_force)
    h = h_length * h_force  # 1 loaded, 0 off; in between a step is within SMOOTHING_BAND widths of its switch
    regime = 1 if h >= 1.0 - _H_BAND else (0 if h <= _H_BAND else -1)
    return spring * h_length * h_force, regime


@kernel_inline
def _tyre_forces(v_lat_R, v_long_R, load_R, v_lat_L, v_long_L, load_L, B, C, D, E):
    """Eqs. (7)-(8): Magic Formula lateral forces at slips alpha = -atan(v_lat / v_long), both wheels.

    atan2 equals the paper's atan for v_long > 0 and stays bounded when a wheel rolls backwards.
    The two wheels are interleaved step by step so that their chains of library calls overlap.
    """
    BaR = -B * math.atan2(v_lat_R, v_long_R)
    BaL = -B * math.atan2(v_lat_L, v_long_L)
    aR = math.atan(BaR)
    aL = math.atan(BaL)
    aR = math.atan(BaR - E * (BaR - aR))
    aL = math.atan(BaL - E * (BaL - aL))
    return load_R * D * math.sin(C * aR), load_L * D * math.sin(C * aL)


@kernel_inline
def _solve_ldlt(M00, M01, M02, M03, M11, M12, M13, M22, M23, M33, r0, r1, r2, r3):
    """Solve M x = r for symmetric positive definite 4x4 M by LDL^T, unrolled (no arrays).

    A 3x3 system is solved exactly by passing M03 = M13 = M23 = 0, M33 = 1, r3 = 0. A matrix that
    is not positive definite (a diverged state) gives NaN.
    """
    d0 = M00
    l10, l20, l30 = M01 / d0, M02 / d0, M03 / d0
    d1 = M11 - l10 * l10 * d0
    l21 = (M12 - l20 * l10 * d0) / d1
    l31 = (M13 - l30 * l10 * d0) / d1
    d2 = M22 - l20 * l20 * d0 - l21 * l21 * d1
    l32 = (M23 - l30 * l20 * d0 - l31 * l21 * d1) / d2
    d3 = M33 - l30 * l30 * d0 - l31 * l31 * d1 - l32 * l32 * d2
    if not (d0 > 0.0 and d1 > 0.0 and d2 > 0.0 and d3 > 0.0):
        return math.nan, math.nan, math.nan, math.nan
    y1 = r1 - l10 * r0
    y2 = r2 - l20 * r0 - l21 * y1
    y3 = r3 - l30 * r0 - l31 * y1 - l32 * y2
    x3 = y3 / d3
    x2 = y2 / d2 - l32 * x3
    x1 = y1 / d1 - l21 * x2 - l31 * x3
    x0 = r0 / d0 - l10 * x1 - l20 * x2 - l30 * x3
    return x0, x1, x2, x3


@kernel_inline
def _contact_code(regime_R, regime_L):
    """Both wheels' regimes as one code: -1 if either is in transition, else 0..3."""
    return -1 if regime_R < 0 or regime_L < 0 else regime_R + 2 * regime_L


@kernel_inline
def _kinematics(psi, theta, phi, u, psid, thetad, phid, ud, s, v, a, p, obstacle, segment):
    """``accelerations`` up to the tyre forces: (M upper triangle, generalized-force terms, tyre
    inputs (v_lat_R, v_long_R, F_R, v_lat_L, v_long_L, F_L), contact code (``_contact_code``)).
    ``segment``: see ``road_height``."""
    l, b, e, f, h, m, k, c, k1, c1, B, C, D, E, tx, ty, tz, g, eps, eps_force = p
    rigid = math.isinf(k1)
    if rigid:
        u = ud = 0.0
    sps, cps, sth, cth = math.sin(psi), math.cos(psi), math.sin(theta), math.cos(theta)
    sph, cph = math.sin(phi), math.cos(phi)

    # road under each tyre, read below the strut tops (x_top: ground-X offset from A)
    xR, xdR, xL, xdL = strut_tops(sps, cps, sth, cth, sph, cph, psid, thetad, phid, v, l, b)
    zR, slopeR = road_height(s + xR, obstacle, 0, segment)
    zL, slopeL = road_height(s + xL, obstacle, 1, segment)
    zdR, zdL = slopeR * xdR, slopeL * xdL  # the road rate under a moving read-out point

    if rigid:
        (M00, M01, M02, M11, M12, M22, in0, in1, in2, gr0, gr1, gr2,
         dR, ddR, vlatR, vlongR, JtR0, JtR1, JtR2, JsR0, JsR1, JsR2,
         dL, ddL, vlatL, vlongL, JtL0, JtL1, JtL2, JsL0, JsL1, JsL2) = _eom3(
            sps, cps, sth, cth, sph, cph, psid, thetad, phid, v, a, zR, zdR, slopeR, zL, zdL, slopeL, l, b, e, f, h, m, tx,
            ty, tz, g)
        M03 = M13 = M23 = in3 = gr3 = JtR3 = JsR3 = JtL3 = JsL3 = 0.0
        M33 = 1.0  # the u row is removed: u_dd = 0 exactly
    else:
        (M00, M01, M02, M03, M11, M12, M13, M22, M23, M33, in0, in1, in2, in3, gr0, gr1, gr2, gr3,
         dR, ddR, vlatR, vlongR, JtR0, JtR1, JtR2, JtR3, JsR0, JsR1, JsR2, JsR3,
         dL, ddL, vlatL, vlongL, JtL0, JtL1, JtL2, JtL3, JsL0, JsL1, JsL2, JsL3) = _eom4(
            sps, cps, sth, cth, sph, cph, psid, thetad, phid, ud, v, a, zR, zdR, slopeR, zL, zdL, slopeL, l, b, e, f, h, m,
            tx, ty, tz, g)

    L0 = _free_length(l, e, h, m, k, g)
    FsR, regime_R = _suspension_force(L0 - dR, ddR, k, c, eps, eps_force)
    FsL, regime_L = _suspension_force(L0 - dL, ddL, k, c, eps, eps_force)
    hitch = 0.0 if rigid else -k1 * u - c1 * ud
    return ((M00, M01, M02, M03, M11, M12, M13, M22, M23, M33),
            (gr0, gr1, gr2, gr3, JsR0, JsR1, JsR2, JsR3, JtR0, JtR1, JtR2, JtR3,
             JsL0, JsL1, JsL2, JsL3, JtL0, JtL1, JtL2, JtL3, in0, in1, in2, in3, hitch),
            (vlatR, vlongR, FsR, vlatL, vlongL, FsL), _contact_code(regime_R, regime_L))


@kernel_inline
def _generalized_accelerations(M, G, FsR, FtR, FsL, FtL):
    """``accelerations`` after the tyre forces: q_dd from M q_dd = Q - inertial."""
    (gr0, gr1, gr2, gr3, JsR0, JsR1, JsR2, JsR3, JtR0, JtR1, JtR2, JtR3,
     JsL0, JsL1, JsL2, JsL3, JtL0, JtL1, JtL2, JtL3, in0, in1, in2, in3, hitch) = G
    # eq. (6): Q = sum_P (d v_P / d q_dot)^T F_P; then M q_dd = Q - inertial (eq. 2)
    r0 = gr0 + JsR0 * FsR + JtR0 * FtR + JsL0 * FsL + JtL0 * FtL - in0
    r1 = gr1 + JsR1 * FsR + JtR1 * FtR + JsL1 * FsL + JtL1 * FtL - in1
    r2 = gr2 + JsR2 * FsR + JtR2 * FtR + JsL2 * FsL + JtL2 * FtL - in2
    r3 = gr3 + JsR3 * FsR + JtR3 * FtR + JsL3 * FsL + JtL3 * FtL + hitch - in3
    return _solve_ldlt(M[0], M[1], M[2], M[3], M[4], M[5], M[6], M[7], M[8], M[9], r0, r1, r2, r3)


@kernel_inline
def accelerations(psi, theta, phi, u, psid, thetad, phid, ud, s, v, a, p, obstacle, segment=BY_POSITION):
    """Generalized accelerations, wheel loads and the contact code (``_contact_code``)
    (psi_dd, theta_dd, phi_dd, u_dd, F_R, F_L, contact).

    Scalars in, tuple out (p: the 20 parameters, obstacle: its 4 numbers, both tuples), so the hot
    loop allocates and reference-counts nothing. ``segment``: the road segment (``road_height``).
    """
    M, G, T, contact = _kinematics(psi, theta, phi, u, psid, thetad, phid, ud, s, v, a, p, obstacle, segment)
    FtR, FtL = _tyre_forces(T[0], T[1], T[2], T[3], T[4], T[5], p[10], p[11], p[12], p[13])
    q0, q1, q2, q3 = _generalized_accelerations(M, G, T[2], FtR, T[5], FtL)
    return q0, q1, q2, q3, T[2], T[5], contact


@kernel_inline
def _tyre_forces_pair(T, p, U, q):
    """``_tyre_forces`` of two trailers (tyre inputs T, U as from ``_kinematics``; parameters p, q),
    the four wheels interleaved step by step: four independent chains of library calls overlap."""
    BaR = -p[10] * math.atan2(T[0], T[1])
    BaL = -p[10] * math.atan2(T[3], T[4])
    BbR = -q[10] * math.atan2(U[0], U[1])
    BbL = -q[10] * math.atan2(U[3], U[4])
    aR = math.atan(BaR)
    aL = math.atan(BaL)
    bR = math.atan(BbR)
    bL = math.atan(BbL)
    aR = math.atan(BaR - p[13] * (BaR - aR))
    aL = math.atan(BaL - p[13] * (BaL - aL))
    bR = math.atan(BbR - q[13] * (BbR - bR))
    bL = math.atan(BbL - q[13] * (BbL - bL))
    return (T[2] * p[12] * math.sin(p[11] * aR), T[5] * p[12] * math.sin(p[11] * aL),
            U[2] * q[12] * math.sin(q[11] * bR), U[5] * q[12] * math.sin(q[11] * bL))


@kernel_jit
def _derivative(x, a, p, obstacle, out):
    """out = x_dot; returns the wheel loads (F_R, F_L)."""
    q0, q1, q2, q3, FR, FL, _ = accelerations(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9],
                                              a, p, obstacle)
    out[0], out[1], out[2], out[3] = x[4], x[5], x[6], x[7]
    out[4], out[5], out[6], out[7] = q0, q1, q2, q3
    out[8], out[9] = x[9], a
    return FR, FL


@kernel_inline
def state_derivative(x, a, p, obstacle, segment):
    """x_dot of the state tuple x (a tuple), the wheel loads (F_R, F_L) and the contact code."""
    q0, q1, q2, q3, FR, FL, contact = accelerations(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9],
                                                    a, p, obstacle, segment)
    return (x[4], x[5], x[6], x[7], q0, q1, q2, q3, x[9], a), FR, FL, contact


@kernel_inline
def state_derivative_pair(x, a, p, obstacle, y, b, q, obstacle_b):
    """``state_derivative`` of two trailers (x, a, p, obstacle and y, b, q, obstacle_b), their library calls
    interleaved stage by stage so that the two independent dependency chains overlap."""
    Mx, Gx, Tx, code_x = _kinematics(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], a, p, obstacle,
                                     BY_POSITION)
    My, Gy, Ty, code_y = _kinematics(y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8], y[9], b, q, obstacle_b,
                                     BY_POSITION)
    FtRx, FtLx, FtRy, FtLy = _tyre_forces_pair(Tx, p, Ty, q)
    x0, x1, x2, x3 = _generalized_accelerations(Mx, Gx, Tx[2], FtRx, Tx[5], FtLx)
    y0, y1, y2, y3 = _generalized_accelerations(My, Gy, Ty[2], FtRy, Ty[5], FtLy)
    return ((x[4], x[5], x[6], x[7], x0, x1, x2, x3, x[9], a), (y[4], y[5], y[6], y[7], y0, y1, y2, y3, y[9], b),
            code_x, code_y)


@kernel_jit
def wheel_loads(x, p, obstacle):
    """Wheel loads (F_R, F_L) at the state tuple x."""
    _, FR, FL, _ = state_derivative(x, 0.0, p, obstacle, BY_POSITION)
    return FR, FL


@kernel_jit
def params_tuple(pj):
    """A parameter row (``PARAM_NAMES`` order) as the tuple the right-hand side takes."""
    return (pj[0], pj[1], pj[2], pj[3], pj[4], pj[5], pj[6], pj[7], pj[8], pj[9],
            pj[10], pj[11], pj[12], pj[13], pj[14], pj[15], pj[16], pj[17], pj[18], pj[19])


@kernel_jit
def obstacle_tuple(oj):
    """An obstacle row (``Obstacle.to_array``) as the tuple the right-hand side takes."""
    return (oj[0], oj[1], oj[2], oj[3])


def rhs(x, a, params, obstacles) -> tuple[np.ndarray, np.ndarray]:
    """Batched right-hand side: (x_dot (n, 10), wheel loads (n, 2)) for states x (n, 10)."""
    x, params, obstacles = np.atleast_2d(x), np.atleast_2d(params), np.atleast_2d(obstacles)
    n = x.shape[0]
    a = np.broadcast_to(np.asarray(a, dtype=np.float64), (n,))
    params = np.broadcast_to(params, (n, len(PARAM_NAMES)))
    obstacles = np.broadcast_to(obstacles, (n, 4))
    xdot, loads = np.empty((n, N_STATE)), np.empty((n, 2))
    for j in range(n):
        xj = np.array(x[j], dtype=np.float64)
        if math.isinf(params[j][8]):
            xj[3] = xj[7] = 0.0
        loads[j] = _derivative(xj, float(a[j]), tuple(map(float, params[j])), tuple(map(float, obstacles[j])), xdot[j])
    return xdot, loads
