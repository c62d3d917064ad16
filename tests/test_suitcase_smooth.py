"""The suitcase in the compliant trailer model (suitcase.smooth) against the rigid suitcase (suitcase.spatial).

Frames: the rigid suitcase's Euler angles are those of its own body frame, pitched by theta0 = -asin(H / l)
(body x along the handle); the trailer model's are those of a level frame. With both wheels down (roll 0) the
yaw angles coincide; a tilted rigid state is compared through ``_level_angles`` (R_level = R Ry(-theta0)).
"""

import math

import numpy as np
import pytest

import trailer_gym
from trailer_gym.trailer import analysis
from trailer_gym.suitcase import SuitcaseParams, simulate_suitcase, suitcase_initial_state
from trailer_gym.suitcase import spatial as S
from trailer_gym.suitcase.smooth import suitcase_as_trailer

RECORD = 0.01  # [s] both models are recorded every 10 ms
RIGID_DT = 1e-3


def _simulate_trailer(T, v, t_end, x0, record_every_step=False):
    """RK4 at half the linear stability limit, rounded so that RECORD is a whole number of steps."""
    n = math.ceil(RECORD / (0.5 * analysis.rk4_stable_dt(T, v)))
    res = trailer_gym.simulate(T, t_end, dt=RECORD / n, speed=v, x0=x0, record_every=1 if record_every_step else n)
    return res, n


def _Ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _level_angles(P, y):
    """(psi, theta, phi) and their rates of the rigid suitcase state y, in the trailer model's level frame."""
    R = np.array(S.rotation(y[0:4])).reshape(3, 3) @ _Ry(-P.pitch0)
    psi, theta, phi = math.atan2(R[1, 0], R[0, 0]), -math.asin(R[2, 0]), math.atan2(R[2, 1], R[2, 2])
    # omega (ground frame) = psi_d Z + theta_d Rz(psi) Y + phi_d Rz(psi) Ry(theta) X
    cz, sz, cy, sy = math.cos(psi), math.sin(psi), math.cos(theta), math.sin(theta)
    E = np.column_stack([[0.0, 0.0, 1.0], [-sz, cz, 0.0], [cz * cy, sz * cy, -sy]])
    return np.array([psi, theta, phi]), np.linalg.solve(E, y[4:7])


def test_both_wheels_down_yaw_matches_rigid_and_converges():
    """Gentle yaw perturbation, v = 1 m/s: both wheels stay down in both models and the compliant yaw history
    converges to the rigid one (psi = 2 atan(tan(psi0/2) exp(-v t / l_h))) as the wheels are stiffened."""
    P = SuitcaseParams()
    v, psi0, t_end = 1.0, 0.05, 3.0
    rigid = simulate_suitcase(P, t_end, speed=v, x0=suitcase_initial_state(P, v, psi=psi0), dt=RIGID_DT,
                              record_every=round(RECORD / RIGID_DT))
    assert rigid.status == "ok" and np.all(rigid.mode == S.BOTH)
    exact = 2 * np.arctan(math.tan(psi0 / 2) * np.exp(-v * rigid.t / P.l_h))
    assert np.abs(rigid.psi - exact).max() < 1e-9
    errors = []
    for deflection in (5e-4, 1e-4):
        T = suitcase_as_trailer(P, wheel_deflection=deflection)
        x0 = trailer_gym.initial_state(v, psi=psi0, psi_d=-v * math.sin(psi0) / P.l_h)
        res, _ = _simulate_trailer(T, v, t_end, x0)
        assert res.ok
        assert res.t.shape == rigid.t.shape and np.allclose(res.t, rigid.t)
        assert res.wheel_loads.min() > 0.5 * T.static_wheel_load  # both wheels stay loaded
        errors.append(float(np.abs(res.q[:, 0] - rigid.psi).max()))
    # measured: 1.1e-4 -> 3.2e-5 rad
    assert errors[0] < 0.1 * psi0
    assert errors[1] < 0.5 * errors[0]


def test_small_tilt_both_models_return_to_rectilinear():
    """Left wheel tilted 5 mm up about the axis A - right wheel, v = 0.5 m/s: both models regain the rectilinear
    motion. The compliant model starts from the same orientation and angular velocity, expressed in its level
    frame: (psi, theta, phi) = (+0.0229, +0.0047, +0.0147) rad. Its roll part is +asin(5 mm / 2b): phi > 0 lowers
    the right wheel in the trailer model (and raises the left), so the left strut is 5 mm longer than the right
    one, whose load is the static one, and the left wheel starts unloaded.

    How they differ after the lift-off (measured, wheel_deflection = 5e-4):
      rigid:     the left wheel lands at 0.056 s (inelastic impact), the suitcase rocks onto the right wheel's
                 pivot (impact R 0.084 s) and back (impact L 0.091 s): 3 impacts, both wheels down from 0.091 s
                 on; level-frame yaw -7e-4 rad right after, then psi ~ exp(-v t / l_h).
      compliant: the landing (0.057 s) bounces: right wheel unloaded 0.075-0.124 s, left again 0.110-0.119 s
                 (2 zero-load intervals after the landing, the counterpart of the rigid model's 2 further
                 impacts, but spread over 65 ms instead of 35 ms); the tyres slip a little sideways where the
                 rigid wheels cannot; |phi| 1e-4 rad at 0.5 s.
      Both: from 1 s on the yaw histories agree to 6e-5 rad and
      decay at the same rate v / l_h.
    """
    P = SuitcaseParams()
    v, lift, t_end = 0.5, 0.005, 4.0
    y0 = suitcase_initial_state(P, v, lift=lift, lifted_wheel="left")
    rigid = simulate_suitcase(P, t_end, speed=v, x0=y0, dt=RIGID_DT, record_every=round(RECORD / RIGID_DT))
    assert rigid.status == "ok" and rigid.mode[-1] == S.BOTH
    assert rigid.wheel_heights[0] == pytest.approx([0.0, lift], abs=1e-9)
    impacts = [e for e in rigid.events if e.kind == "impact"]
    assert impacts and impacts[0].wheel == "left"
    assert np.abs(rigid.phi[rigid.t > 1.0]).max() < 1e-6
    rigid_psi = np.array([_level_angles(P, y)[0][0] for y in rigid.state])

    angles, rates = _level_angles(P, y0)
    assert angles[2] == pytest.approx(math.asin(lift / (2 * P.b)), rel=0.02)  # the roll part, left wheel up: > 0
    T = suitcase_as_trailer(P)
    x0 = trailer_gym.initial_state(v, psi=angles[0], theta=angles[1], phi=angles[2], psi_d=rates[0],
                                   theta_d=rates[1], phi_d=rates[2])
    res, n = _simulate_trailer(T, v, t_end, x0, record_every_step=True)
    assert res.ok
    static = T.static_wheel_load
    assert res.wheel_loads[0, 0] == pytest.approx(static, rel=0.02)  # right strut at its static length
    assert res.wheel_loads[0, 1] == 0.0  # left wheel lifted
    loaded = res.wheel_loads[:, 1] > 1e-6 * static
    assert loaded.any() and res.t[np.argmax(loaded)] < 0.2  # it lands
    late = res.t > t_end - 1.0
    assert np.abs(res.q[late, 2]).max() < 1e-4  # roll amplitude small at the end
    assert res.wheel_loads[-1] == pytest.approx([static, static], rel=0.01)
    tr = res.t[::n]
    assert np.allclose(tr, rigid.t)
    after = tr >= 1.0
    assert np.abs(res.q[::n, 0][after] - rigid_psi[after]).max() < 2e-3


def test_wheel_deflection_is_the_static_deflection():
    P = SuitcaseParams()
    T = suitcase_as_trailer(P, wheel_deflection=5e-4)
    assert T.static_wheel_load == pytest.approx(42.913, rel=1e-3)  # = the rigid suitcase's, m g d_C / (2 l_h)
    assert T.free_length - T.h == pytest.approx(5e-4, rel=1e-6)
