"""Spatial towed suitcase: non-smooth, non-holonomic rigid body on two wheels (suitcase_models.md §8).

A rigid body is pulled at its handle point A (a spherical joint moving at v_A = [v, u_d, 0], height
H) and rolls on two point-like wheel contacts without lateral slip. Four motion states: both wheels
down, right only, left only, airborne; the state changes at wheel impacts and lift-offs.

Equations (all vectors in ground components; §8.3): Euler's equation about A,

    Theta_A^w omega_dot + omega x Theta_A^w omega = rho_C x (-m g Z - m a_A) + sum_k rho_k x F_k,

with the contact forces F_k = lambda_N d_k (normal, d_k the road normal) and lambda_S n (lateral, n
the axle direction projected on the ground, eq. 8 of the seed paper) of the active rows. Each
active row is an acceleration-level constraint with Baumgarte stabilisation (gains of
SuitcaseParams); with G the rows (rho_P x d)^T, the multipliers follow from the Schur complement
G W G^T lambda = beta - G W tau, W = (Theta_A^w)^-1. Both wheels down: normals at L and R and one
lateral row at the axle midpoint O (the two laterals coincide, §8.2); one wheel: its normal and
lateral rows; airborne: none.

Events are located inside the RK4 step by regula falsi on the step length (not at the next grid
point): a free wheel meeting the road (impact), an active wheel's normal force turning negative
(lift-off), a rolling wheel passing a kink of the obstacle profile, the centre of mass passing the
vertical plane through A and the support wheel (overturn). After every switch the new contact set
is made consistent by enumeration (active normal forces >= 0, touching inactive wheels not
accelerating into the road); where no set is consistent (a Painleve-type case of rigid no-slip
contact) the touching wheels are kept and the case is counted.

Impact of wheel j (§8.4): impulses at A and j only; normal velocity -e_n times the approach velocity
(0 when that rebound is below ``settle_speed``: no Zeno chatter), lateral sticking at j. It
conserves the angular momentum about the axis A-j. If the other wheel would then still move into
the road or stay on it, the impulse is solved with both wheels (normals at L and R, lateral at O).
"""

from __future__ import annotations

import math

import numba
import numpy as np

# parameter indices (SUITCASE_PARAM_NAMES order)
_M, _L, _B, _E, _F, _H, _TX, _TY, _TZ, _RW, _G, _EN, _VS, _KP, _KD = range(15)
N_STATE = 11  # quaternion (4), omega (3, ground frame), X_A, v, u_A, u_A_d
RIGHT, LEFT = 0, 1
# modes: bit 0 right wheel down, bit 1 left wheel down, bit 2 lateral no-slip released (sliding)
AIRBORNE, RIGHT_ONLY, LEFT_ONLY, BOTH, SLIDING = 0, 1, 2, 3, 4
MODE_NAMES = ("airborne", "right", "left", "both", "airborne", "right sliding", "left sliding", "both sliding")
# event kinds
IMPACT, LIFT_OFF, OVERTURN, KINK, STICK = 0, 1, 2, 3, 4
EVENT_NAMES = ("impact", "lift-off", "overturn", "kink", "stick")
# run status
OK, OVERTURNED, DIVERGED, EVENT_OVERFLOW = 0, 1, 2, 3
STATUS_NAMES = ("ok", "overturned", "diverged", "event_overflow")

_jit = numba.njit(cache=True, error_model="numpy")


# ---------------------------------------------------------------- small vector algebra (tuples)
@_jit
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@_jit
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@_jit
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@_jit
def _scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


@_jit
def _matvec(R, x):
    return (R[0] * x[0] + R[1] * x[1] + R[2] * x[2],
            R[3] * x[0] + R[4] * x[1] + R[5] * x[2],
            R[6] * x[0] + R[7] * x[1] + R[8] * x[2])


@_jit
def _matTvec(R, x):
    return (R[0] * x[0] + R[3] * x[1] + R[6] * x[2],
            R[1] * x[0] + R[4] * x[1] + R[7] * x[2],
            R[2] * x[0] + R[5] * x[1] + R[8] * x[2])


@_jit
def rotation(q):
    """Row-major rotation matrix of the unit quaternion (w, x, y, z)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    return (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y))


@_jit
def euler_angles(q):
    """(psi, theta, phi) of R = Rz(psi) Ry(theta) Rx(phi), the seed paper's convention (eq. 4)."""
    R = rotation(q)
    return math.atan2(R[3], R[0]), -math.asin(min(1.0, max(-1.0, R[6]))), math.atan2(R[7], R[8])


@_jit
def quaternion(psi, theta, phi):
    cz, sz = math.cos(psi / 2), math.sin(psi / 2)
    cy, sy = math.cos(theta / 2), math.sin(theta / 2)
    cx, sx = math.cos(phi / 2), math.sin(phi / 2)
    return (cz * cy * cx + sz * sy * sx, cz * cy * sx - sz * sy * cx,
            cz * sy * cx + sz * cy * sx, sz * cy * cx - cz * sy * sx)


# ---------------------------------------------------------------- road profile (§8.5)
@_jit
def profile(x, wheel, obstacle):
    """(dz, dz/dx, d2z/dx2) of the road under ``wheel`` at ground X = x.

    obstacle = (wheel index or -1, ground X of the cylinder axis, r0, wheel radius r_w): the path
    of the contact point of a wheel of radius r_w rolling over a cylinder of radius r0 (§8.5).
    """
    if obstacle[0] != wheel:
        return 0.0, 0.0, 0.0
    r0, rw = obstacle[2], obstacle[3]
    s = x - obstacle[1]
    s_c = 2.0 * math.sqrt(rw * r0)
    if abs(s) >= s_c:
        return 0.0, 0.0, 0.0
    rho2 = (rw + r0) ** 2
    root = math.sqrt(rho2 - s * s)
    return root + r0 - rw, -s / root, -rho2 / (root * root * root)


# ---------------------------------------------------------------- geometry of a state
@_jit
def _body_points(p):
    l, b, e, f = p[_L], p[_B], p[_E], p[_F]
    return (-l, -b, 0.0), (-l, b, 0.0), (-l, 0.0, 0.0), (-(l - e), 0.0, f)


@_jit
def inertia_about_A(p):
    """Theta_A = Theta_C + m (|p_C|^2 I - p_C p_C^T) in body axes, row-major (§8.1)."""
    cx, cy, cz = -(p[_L] - p[_E]), 0.0, p[_F]
    m, r2 = p[_M], cx * cx + cy * cy + cz * cz
    return (p[_TX] + m * (r2 - cx * cx), -m * cx * cy, -m * cx * cz,
            -m * cy * cx, p[_TY] + m * (r2 - cy * cy), -m * cy * cz,
            -m * cz * cx, -m * cz * cy, p[_TZ] + m * (r2 - cz * cz))


@_jit
def _inv3(A):
    a, b, c, d, e, f, g, h, i = A
    co0, co1, co2 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co0 + b * co1 + c * co2
    r = 1.0 / det
    return (co0 * r, (c * h - b * i) * r, (b * f - c * e) * r,
            co1 * r, (a * i - c * g) * r, (c * d - a * f) * r,
            co2 * r, (b * g - a * h) * r, (a * e - b * d) * r)


@_jit
def _world_tensor(R, T_body):
    """R T R^T for a body-axes tensor T (row-major)."""
    out = np.empty(9)
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                for n in range(3):
                    s += R[3 * i + k] * T_body[3 * k + n] * R[3 * j + n]
            out[3 * i + j] = s
    return (out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8])


@_jit
def _axle_direction(R, omega):
    """n: the axle projected on the ground, normalized, and its rate n_dot (§8.2-8.3)."""
    y = (R[1], R[4], R[7])
    yh = (y[0], y[1], 0.0)
    norm = math.sqrt(yh[0] * yh[0] + yh[1] * yh[1])
    n = (yh[0] / norm, yh[1] / norm, 0.0)
    yd = _cross(omega, y)
    ydh = (yd[0], yd[1], 0.0)
    nd_par = _dot(n, ydh)
    nd = ((ydh[0] - n[0] * nd_par) / norm, (ydh[1] - n[1] * nd_par) / norm, 0.0)
    return n, nd


@_jit
def _geometry(y, p, obstacle):
    """Positions, velocities and road data of both wheels for state y.

    Returns (R, rho (R, L, O, C), wheel heights g, their rates gd, road normals d, curvature terms
    dz'' X_dot^2, ground X of the wheels).
    """
    q = (y[0], y[1], y[2], y[3])
    omega = (y[4], y[5], y[6])
    R = rotation(q)
    pR, pL, pO, pC = _body_points(p)
    rhoR, rhoL, rhoO, rhoC = _matvec(R, pR), _matvec(R, pL), _matvec(R, pO), _matvec(R, pC)
    vA = (y[8], y[10], 0.0)
    out_g = np.empty(2)
    out_gd = np.empty(2)
    out_d = np.empty((2, 3))
    out_curv = np.empty(2)
    out_x = np.empty(2)
    for k in range(2):
        rho = rhoR if k == 0 else rhoL
        vel = _add(vA, _cross(omega, rho))
        x = y[7] + rho[0]
        dz, slope, curv = profile(x, k, obstacle)
        d = (-slope, 0.0, 1.0)
        out_g[k] = p[_H] + rho[2] - dz
        out_gd[k] = _dot(d, vel)
        out_d[k, 0], out_d[k, 1], out_d[k, 2] = d
        out_curv[k] = curv * vel[0] * vel[0]
        out_x[k] = x
    return R, rhoR, rhoL, rhoO, rhoC, out_g, out_gd, out_d, out_curv, out_x


@_jit
def _solve_small(A, r, n):
    """Solve the n x n (n <= 3) system A x = r by Gaussian elimination with partial pivoting."""
    x = np.zeros(3)
    M = A.copy()
    b = r.copy()
    for c in range(n):
        piv = c
        for i in range(c + 1, n):
            if abs(M[i, c]) > abs(M[piv, c]):
                piv = i
        if piv != c:
            for j in range(n):
                M[c, j], M[piv, j] = M[piv, j], M[c, j]
            b[c], b[piv] = b[piv], b[c]
        for i in range(c + 1, n):
            fac = M[i, c] / M[c, c]
            for j in range(c, n):
                M[i, j] -= fac * M[c, j]
            b[i] -= fac * b[c]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= M[i, j] * x[j]
        x[i] = s / M[i, i]
    return x


@_jit
def _constraint_rows(y, mode, accel_A, p, obstacle, geo):
    """Active rows G (3 x 3, first nc used), their acceleration-level right-hand sides beta (with
    Baumgarte terms) and the wheel of each normal row (-1: the lateral row)."""
    R, rhoR, rhoL, rhoO, rhoC, g, gd, d, curv, xw = geo
    omega = (y[4], y[5], y[6])
    vA = (y[8], y[10], 0.0)
    n, nd = _axle_direction(R, omega)
    kp, kd = p[_KP], p[_KD]
    G = np.zeros((3, 3))
    beta = np.zeros(3)
    wheel_of_row = np.full(3, -1)
    nc = 0
    for k in range(2):
        if mode & (1 << k):
            rho = rhoR if k == 0 else rhoL
            dk = (d[k, 0], d[k, 1], d[k, 2])
            row = _cross(rho, dk)
            G[nc, 0], G[nc, 1], G[nc, 2] = row
            centripetal = _cross(omega, _cross(omega, rho))
            beta[nc] = curv[k] - kd * gd[k] - kp * g[k] - _dot(dk, _add(accel_A, centripetal))
            wheel_of_row[nc] = k
            nc += 1
    contacts = mode & BOTH
    if contacts != AIRBORNE and not (mode & SLIDING):
        rho = rhoO if contacts == BOTH else (rhoR if contacts == RIGHT_ONLY else rhoL)
        vel = _add(vA, _cross(omega, rho))
        row = _cross(rho, n)
        G[nc, 0], G[nc, 1], G[nc, 2] = row
        centripetal = _cross(omega, _cross(omega, rho))
        beta[nc] = -kd * _dot(n, vel) - _dot(nd, vel) - _dot(n, _add(accel_A, centripetal))
        nc += 1
    return G, beta, wheel_of_row, nc, n


@_jit
def dynamics(y, mode, a_long, a_lat, p, obstacle):
    """(y_dot (11), normal forces [N_R, N_L] (N), lateral force S (N), relative normal accelerations
    of both wheels (m/s^2)) for state y in ``mode``."""
    geo = _geometry(y, p, obstacle)
    R, rhoR, rhoL, rhoO, rhoC = geo[0], geo[1], geo[2], geo[3], geo[4]
    d, curv = geo[7], geo[8]
    omega = (y[4], y[5], y[6])
    accel_A = (a_long, a_lat, 0.0)
    TA = inertia_about_A(p)
    Tw = _world_tensor(R, TA)
    W = _world_tensor(R, _inv3(TA))
    m = p[_M]
    gravity_and_inertia = (-m * a_long, -m * a_lat, -m * p[_G])
    tau = _add(_cross(rhoC, gravity_and_inertia), _scale(-1.0, _cross(omega, _matvec(Tw, omega))))
    G, beta, wheel_of_row, nc, n = _constraint_rows(y, mode, accel_A, p, obstacle, geo)
    Wtau = _matvec(W, tau)
    lam = np.zeros(3)
    if nc > 0:
        A = np.zeros((3, 3))
        r = np.zeros(3)
        for i in range(nc):
            Gi = (G[i, 0], G[i, 1], G[i, 2])
            WGi = _matvec(W, Gi)
            for j in range(nc):
                A[j, i] = G[j, 0] * WGi[0] + G[j, 1] * WGi[1] + G[j, 2] * WGi[2]
            r[i] = beta[i] - _dot(Gi, Wtau)
        lam = _solve_small(A, r, nc)
    torque = tau
    for i in range(nc):
        torque = _add(torque, _scale(lam[i], (G[i, 0], G[i, 1], G[i, 2])))
    wd = _matvec(W, torque)
    normals = np.zeros(2)
    lateral = 0.0
    for i in range(nc):
        k = wheel_of_row[i]
        if k >= 0:
            normals[k] = lam[i] * math.sqrt(d[k, 0] ** 2 + 1.0)
        else:
            lateral = lam[i]
    rel_acc = np.empty(2)  # d . r_ddot - dz'' X_dot^2 (excluding Baumgarte): > 0 means leaving the road
    for k in range(2):
        rho = rhoR if k == 0 else rhoL
        acc = _add(_add(accel_A, _cross(wd, rho)), _cross(omega, _cross(omega, rho)))
        rel_acc[k] = d[k, 0] * acc[0] + d[k, 2] * acc[2] - curv[k]
    # quaternion rate with the angular velocity in ground components: q_dot = (0, omega) (x) q / 2
    q0, q1, q2, q3 = y[0], y[1], y[2], y[3]
    w0, w1, w2 = omega
    ydot = np.empty(N_STATE)
    ydot[0] = 0.5 * (-w0 * q1 - w1 * q2 - w2 * q3)
    ydot[1] = 0.5 * (w0 * q0 + w1 * q3 - w2 * q2)
    ydot[2] = 0.5 * (-w0 * q3 + w1 * q0 + w2 * q1)
    ydot[3] = 0.5 * (w0 * q2 - w1 * q1 + w2 * q0)
    ydot[4], ydot[5], ydot[6] = wd
    ydot[7], ydot[8], ydot[9], ydot[10] = y[8], a_long, y[10], a_lat
    return ydot, normals, lateral, rel_acc


@_jit
def _rk4(y, mode, h, a_long, a_lat, p, obstacle):
    k1 = dynamics(y, mode, a_long, a_lat, p, obstacle)[0]
    k2 = dynamics(y + 0.5 * h * k1, mode, a_long, a_lat, p, obstacle)[0]
    k3 = dynamics(y + 0.5 * h * k2, mode, a_long, a_lat, p, obstacle)[0]
    k4 = dynamics(y + h * k3, mode, a_long, a_lat, p, obstacle)[0]
    out = y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    norm = math.sqrt(out[0] ** 2 + out[1] ** 2 + out[2] ** 2 + out[3] ** 2)
    out[0:4] /= norm
    return out


# ---------------------------------------------------------------- events
N_EVENT_FUNCS = 8  # impact R, impact L, lift-off R, lift-off L, kink entry, kink exit, overturn, stick


@_jit
def _overturn_margin(y, mode, p, geo):
    """> 0 while C is on the inner side of the vertical plane through A and the support wheel."""
    mode &= BOTH
    if mode == BOTH:
        return 1.0
    R, rhoR, rhoL, rhoC, g = geo[0], geo[1], geo[2], geo[4], geo[5]
    support = RIGHT if (mode == RIGHT_ONLY or (mode == AIRBORNE and g[0] < g[1])) else LEFT
    rs = rhoR if support == RIGHT else rhoL
    ro = rhoL if support == RIGHT else rhoR
    nv = (-rs[1], rs[0], 0.0)  # Z x rho_support: horizontal normal of the plane
    side_other = _dot(nv, ro)
    return _dot(nv, rhoC) * (1.0 if side_other > 0 else -1.0)


@_jit
def _event_values(y, mode, a_long, a_lat, p, obstacle):
    geo = _geometry(y, p, obstacle)
    g, xw = geo[5], geo[9]
    vals = np.full(N_EVENT_FUNCS, 1.0)
    _, normals, _, _ = dynamics(y, mode, a_long, a_lat, p, obstacle)
    for k in range(2):
        if mode & (1 << k):
            vals[2 + k] = normals[k] + 1e-9 * p[_M] * p[_G]  # lift-off when N turns negative
        else:
            vals[k] = g[k] + 1e-9  # impact when the free wheel reaches the road
    k = int(obstacle[0])
    if k >= 0 and (mode & (1 << k)):
        s_c = 2.0 * math.sqrt(obstacle[2] * obstacle[3])
        vals[4] = xw[k] - (obstacle[1] - s_c)
        vals[5] = xw[k] - (obstacle[1] + s_c)
    vals[6] = _overturn_margin(y, mode, p, geo)
    if mode & SLIDING:  # a sliding contact sticks again when its lateral velocity passes zero
        vals[7] = _lateral_slip(y, mode, geo)
    return vals


@_jit
def _lateral_slip(y, mode, geo):
    R, rhoR, rhoL, rhoO = geo[0], geo[1], geo[2], geo[3]
    n, _ = _axle_direction(R, (y[4], y[5], y[6]))
    contacts = mode & BOTH
    rho = rhoO if contacts == BOTH else (rhoR if contacts == RIGHT_ONLY else rhoL)
    return _dot(n, _add((y[8], y[10], 0.0), _cross((y[4], y[5], y[6]), rho)))


@_jit
def _triggered(f0, f1, i):
    if i == 4 or i == 5:  # kinks: any sign change
        return (f0 > 0) != (f1 > 0)
    if i == 7:  # re-sticking: the slip velocity changes sign (not merely leaves zero after a switch)
        return abs(f0) > 1e-12 and (f0 > 0) != (f1 > 0)
    return f0 >= 0.0 and f1 < 0.0


@_jit
def _locate(y0, mode, h, f0, f1, i, a_long, a_lat, p, obstacle):
    """Step length in (0, h] at which event function i crosses zero (Illinois regula falsi)."""
    lo, hi, flo, fhi = 0.0, h, f0, f1
    side = 0
    t = h
    for _ in range(60):
        t = (lo * fhi - hi * flo) / (fhi - flo)
        if not (lo < t < hi):
            t = 0.5 * (lo + hi)
        ft = _event_values(_rk4(y0, mode, t, a_long, a_lat, p, obstacle), mode, a_long, a_lat, p, obstacle)[i]
        if (ft > 0) == (flo > 0):
            lo, flo = t, ft
            if side == -1:
                fhi *= 0.5
            side = -1
        else:
            hi, fhi = t, ft
            if side == 1:
                flo *= 0.5
            side = 1
        if hi - lo < 1e-13 + 1e-10 * h:
            break
    return hi


# ---------------------------------------------------------------- impacts and contact sets
@_jit
def _impulse(y, rows_G, targets, nrows, p):
    """omega+ = omega- + W G^T (G W G^T)^-1 (c - G omega-)  (§8.4)."""
    R = rotation((y[0], y[1], y[2], y[3]))
    W = _world_tensor(R, _inv3(inertia_about_A(p)))
    omega = (y[4], y[5], y[6])
    A = np.zeros((3, 3))
    r = np.zeros(3)
    for i in range(nrows):
        Gi = (rows_G[i, 0], rows_G[i, 1], rows_G[i, 2])
        WGi = _matvec(W, Gi)
        for j in range(nrows):
            A[j, i] = rows_G[j, 0] * WGi[0] + rows_G[j, 1] * WGi[1] + rows_G[j, 2] * WGi[2]
        r[i] = targets[i] - _dot(Gi, omega)
    mu = _solve_small(A, r, nrows)
    dw = (0.0, 0.0, 0.0)
    for i in range(nrows):
        dw = _add(dw, _scale(mu[i], (rows_G[i, 0], rows_G[i, 1], rows_G[i, 2])))
    dw = _matvec(W, dw)
    out = y.copy()
    out[4], out[5], out[6] = y[4] + dw[0], y[5] + dw[1], y[6] + dw[2]
    return out


@_jit
def _impact_rows(y, wheels_mask, target_normal, p, obstacle, lateral=True):
    """Rows and targets of an impulse with the normals of ``wheels_mask`` and (optionally) the lateral row."""
    geo = _geometry(y, p, obstacle)
    R, rhoR, rhoL, rhoO, d = geo[0], geo[1], geo[2], geo[3], geo[7]
    omega = (y[4], y[5], y[6])
    vA = (y[8], y[10], 0.0)
    n, _ = _axle_direction(R, omega)
    G = np.zeros((3, 3))
    c = np.zeros(3)
    nr = 0
    for k in range(2):
        if wheels_mask & (1 << k):
            rho = rhoR if k == 0 else rhoL
            dk = (d[k, 0], d[k, 1], d[k, 2])
            row = _cross(rho, dk)
            G[nr, 0], G[nr, 1], G[nr, 2] = row
            c[nr] = target_normal[k] - _dot(dk, vA)  # d . (v_A + omega x rho) = target
            nr += 1
    if not lateral:
        return G, c, nr
    rho = rhoO if wheels_mask == BOTH else (rhoR if wheels_mask == RIGHT_ONLY else rhoL)
    row = _cross(rho, n)
    G[nr, 0], G[nr, 1], G[nr, 2] = row
    c[nr] = -_dot(n, vA)  # lateral sticking
    return G, c, nr + 1


@_jit
def _impact(y, mode, j, p, obstacle):
    """Impact of wheel j; returns (new state, new mode before the consistency check)."""
    geo = _geometry(y, p, obstacle)
    gd = geo[6]
    approach = gd[j]
    rebound = -p[_EN] * approach
    if rebound < p[_VS]:
        rebound = 0.0
    target = np.zeros(2)
    target[j] = rebound
    other = 1 - j
    G, c, nr = _impact_rows(y, 1 << j, target, p, obstacle)
    y1 = _impulse(y, G, c, nr, p)
    new_mode = (1 << j) if rebound == 0.0 else AIRBORNE
    if mode & (1 << other):
        gd1 = _geometry(y1, p, obstacle)[6]
        if gd1[other] > p[_VS]:
            pass  # rocking transfer: the other wheel leaves the road
        else:  # the other wheel stays down: impulse with both wheels
            G, c, nr = _impact_rows(y, BOTH, target, p, obstacle)
            y1 = _impulse(y, G, c, nr, p)
            new_mode = BOTH if rebound == 0.0 else (1 << other)
    return y1, new_mode


@_jit
def _consistent_mode(y, touching, a_long, a_lat, p, obstacle):
    """The first consistent contact set within ``touching``: active normal forces >= 0, touching
    inactive wheels not accelerating into the road. Sticking sets are tried first, then airborne,
    then sets whose lateral no-slip is released (sliding: the Painleve-type case where rigid
    no-slip contact has no consistent solution; a vanishing normal load cannot hold the wheel
    sideways). Returns (mode, whether a sticking or airborne set was consistent)."""
    tol_f = 1e-9 * p[_M] * p[_G]
    candidates = (BOTH, RIGHT_ONLY, LEFT_ONLY, AIRBORNE, BOTH | SLIDING, RIGHT_ONLY | SLIDING, LEFT_ONLY | SLIDING)
    for mode in candidates:
        if ((mode & BOTH) & touching) != (mode & BOTH):
            continue
        _, normals, _, rel_acc = dynamics(y, mode, a_long, a_lat, p, obstacle)
        ok = True
        for k in range(2):
            if mode & (1 << k):
                ok = ok and normals[k] >= -tol_f
            elif touching & (1 << k):
                ok = ok and rel_acc[k] >= -1e-9
        if ok:
            return mode, not (mode & SLIDING)
    return touching, False


@_jit
def touching_wheels(y, p, obstacle):
    geo = _geometry(y, p, obstacle)
    g, gd = geo[5], geo[6]
    mask = 0
    for k in range(2):
        if g[k] <= 1e-6 and gd[k] <= p[_VS]:
            mask |= 1 << k
    return mask


@_jit
def project_velocity(y, mode, p, obstacle):
    """Make omega satisfy the velocity constraints of ``mode`` (a metric projection, like an impulse)."""
    if mode & BOTH == AIRBORNE:
        return y.copy()
    G, c, nr = _impact_rows(y, mode & BOTH, np.zeros(2), p, obstacle, not (mode & SLIDING))
    return _impulse(y, G, c, nr, p)


# ---------------------------------------------------------------- the stepping loop
@_jit
def advance(y, mode, t, dt, n_steps, a_long, a_lat, p, obstacle, events, n_events, stats):
    """Advance one suitcase n_steps steps of dt with located events.

    events: (max, 3) array receiving (time, kind, wheel); n_events: events already stored; stats:
    [painleve count]. Returns (y, mode, t, n_events, status).
    """
    max_events = events.shape[0]
    if (mode & BOTH) != BOTH and _overturn_margin(y, mode, p, _geometry(y, p, obstacle)) < 0:
        return y, mode, t, n_events, OVERTURNED  # already past the static tipping plane
    for _ in range(n_steps):
        remaining = dt
        for _sub in range(64):
            y1 = _rk4(y, mode, remaining, a_long, a_lat, p, obstacle)
            f0 = _event_values(y, mode, a_long, a_lat, p, obstacle)
            f1 = _event_values(y1, mode, a_long, a_lat, p, obstacle)
            first, h_first = -1, remaining
            for i in range(N_EVENT_FUNCS):
                if _triggered(f0[i], f1[i], i):
                    h_i = _locate(y, mode, remaining, f0[i], f1[i], i, a_long, a_lat, p, obstacle)
                    if h_i <= h_first:
                        first, h_first = i, h_i
            if first < 0:
                y = y1
                t += remaining
                break
            y = _rk4(y, mode, h_first, a_long, a_lat, p, obstacle)
            t += h_first
            remaining -= h_first
            kind, wheel = KINK, -1
            if first == 6:
                kind = OVERTURN
            elif first == 7:
                kind = STICK
                mode &= BOTH
                y = project_velocity(y, mode, p, obstacle)
            elif first <= 1:
                kind, wheel = IMPACT, first
                y, mode = _impact(y, mode, first, p, obstacle)
            elif first <= 3:
                kind, wheel = LIFT_OFF, first - 2
                mode &= ~(1 << wheel)
            else:
                wheel = int(obstacle[0])
                gd = _geometry(y, p, obstacle)[6]
                if gd[wheel] < -p[_VS]:  # the new slope points into the wheel's path: an impact
                    y, mode = _impact(y, mode, wheel, p, obstacle)
                    kind = IMPACT
                elif gd[wheel] > p[_VS]:  # the road falls away faster than the wheel: airborne
                    mode &= ~(1 << wheel)
                    kind = LIFT_OFF
            if n_events < max_events:
                events[n_events, 0], events[n_events, 1], events[n_events, 2] = t, kind, wheel
                n_events += 1
            else:
                return y, mode, t, n_events, EVENT_OVERFLOW
            if kind == OVERTURN:
                return y, mode, t, n_events, OVERTURNED
            touching = (mode & BOTH) | touching_wheels(y, p, obstacle)
            new_mode, consistent = _consistent_mode(y, touching, a_long, a_lat, p, obstacle)
            if not consistent:
                stats[0] += 1
            if new_mode != mode:
                y = project_velocity(y, new_mode, p, obstacle)
                mode = new_mode
            if remaining <= 1e-12 * dt:
                break
        total = 0.0
        for i in range(N_STATE):
            total += y[i]
        if not math.isfinite(total):
            return y, mode, t, n_events, DIVERGED
    return y, mode, t, n_events, OK


@_jit
def observe(y, mode, a_long, a_lat, p, obstacle):
    """(psi, theta, phi, wheel heights [R, L], normal forces [R, L], lateral force)."""
    psi, theta, phi = euler_angles((y[0], y[1], y[2], y[3]))
    geo = _geometry(y, p, obstacle)
    _, normals, lateral, _ = dynamics(y, mode, a_long, a_lat, p, obstacle)
    return psi, theta, phi, geo[5][0], geo[5][1], normals[0], normals[1], lateral


@_jit
def energy(y, p):
    """Kinetic energy relative to the hand point A plus gravitational energy (J)."""
    R = rotation((y[0], y[1], y[2], y[3]))
    Tw = _world_tensor(R, inertia_about_A(p))
    omega = (y[4], y[5], y[6])
    rhoC = _matvec(R, _body_points(p)[3])
    return 0.5 * _dot(omega, _matvec(Tw, omega)) + p[_M] * p[_G] * (p[_H] + rhoC[2])


@_jit
def angular_momentum_about(y, p, axis):
    R = rotation((y[0], y[1], y[2], y[3]))
    Tw = _world_tensor(R, inertia_about_A(p))
    return _dot(axis, _matvec(Tw, (y[4], y[5], y[6])))
