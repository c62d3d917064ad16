"""Spatial suitcase against the oracles of docs/suitcase.md#test-oracles and basic invariants."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from trailer_gym import SpeedProfile
from trailer_gym.suitcase import (SuitcaseObstacle, SuitcaseParams, critical_obstacle, simulate_suitcase,
                                  suitcase_initial_state)
from trailer_gym.suitcase import spatial as S
from trailer_gym.suitcase.simulation import NO_OBSTACLE


@pytest.fixture
def params():
    return SuitcaseParams()


def test_two_wheel_yaw_follows_the_closed_form(params):
    v, psi0 = 1.5, 0.3
    res = simulate_suitcase(params, 1.0, speed=v, x0=suitcase_initial_state(params, v, psi=psi0))
    expected = 2 * np.arctan(np.tan(psi0 / 2) * np.exp(-v * res.t / params.l_h))
    assert set(res.mode) == {S.BOTH} and res.status == "ok"
    np.testing.assert_allclose(res.psi, expected, atol=1e-10)


def test_lateral_hand_motion_steers_by_the_no_slip_law(params):
    """Both wheels down: psi_dot = (u_d cos psi - v sin psi) / l_h (docs/suitcase.md#contact-modes)."""
    v, ud = 1.2, 0.3
    x0 = suitcase_initial_state(params, v)
    x0[10] = ud
    x0 = S.project_velocity(x0, S.BOTH, params.to_array(), NO_OBSTACLE)
    res = simulate_suitcase(params, 2.0, speed=v, x0=x0)
    sol = solve_ivp(lambda t, p: [(ud * math.cos(p[0]) - v * math.sin(p[0])) / params.l_h], (0, 2.0), [0.0],
                    t_eval=res.t, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(res.psi, sol.y[0], atol=1e-9)


def test_steady_wheel_load_sum(params):
    res = simulate_suitcase(params, 0.5, speed=1.0)
    th0 = params.pitch0
    d_C = (params.l - params.e) * math.cos(th0) - params.f * math.sin(th0)  # horizontal A to C
    np.testing.assert_allclose(res.normal_forces.sum(axis=1), params.m * params.g * d_C / params.l_h, rtol=1e-9)
    np.testing.assert_allclose(res.phi, 0.0, atol=1e-12)


def _static_tip_lift(p: SuitcaseParams) -> float:
    """Lift of the left wheel at which C crosses the vertical plane through A and the right contact
    (rotation about the A-right-contact axis; independent geometry)."""
    th = p.pitch0
    Ry = np.array([[math.cos(th), 0, math.sin(th)], [0, 1, 0], [-math.sin(th), 0, math.cos(th)]])
    rR, rL, rC = (Ry @ np.array(x) for x in ([-p.l, -p.b, 0.0], [-p.l, p.b, 0.0], [-(p.l - p.e), 0.0, p.f]))
    u = rR / np.linalg.norm(rR)
    nv = np.cross([0, 0, 1.0], u)
    nv /= np.linalg.norm(nv)

    def rot(x, a):
        par = u * (u @ x)
        return par + math.cos(a) * (x - par) + math.sin(a) * np.cross(u, x - par)

    cp = rC - u * (u @ rC)
    alpha = math.atan2(-(nv @ cp), nv @ np.cross(u, cp))  # nv . rot(C) = 0
    candidates = [alpha, alpha + math.pi, alpha - math.pi]
    lifts = [rot(rL, a)[2] + p.H for a in candidates]  # height above the road (A is at H)
    return min(z for z in lifts if z > 0)


def test_static_tipping_at_rest(params):
    h_tip = _static_tip_lift(params)
    assert 0.05 < h_tip < 0.3
    below = simulate_suitcase(params, 3.0, speed=0.0, x0=suitcase_initial_state(params, 0.0, lift=0.97 * h_tip))
    above = simulate_suitcase(params, 3.0, speed=0.0, x0=suitcase_initial_state(params, 0.0, lift=1.03 * h_tip))
    assert below.status == "ok" and below.mode[-1] == S.BOTH
    assert above.status == "overturned"  # past the tipping plane: over at once
    assert below.events[0].kind == "impact"  # it fell back onto the lifted wheel


def test_impact_conserves_angular_momentum_about_the_hand_to_wheel_axis(params):
    p = params.to_array()
    for v in (0.0, 1.5):
        y = suitcase_initial_state(params, v, psi=0.1)
        R = np.array(S.rotation(y[:4])).reshape(3, 3)
        rho_R = R @ np.array(S.body_points(p)[0])
        rho_L = R @ np.array(S.body_points(p)[1])
        u_R = rho_R / np.linalg.norm(rho_R)
        for sign in (1.0, -1.0):
            trial = y.copy()
            trial[4:7] += sign * 0.8 * u_R
            if S.geometry(trial, p, NO_OBSTACLE)[6][1] < 0:
                y = trial
                break
        gd = S.geometry(y, p, NO_OBSTACLE)[6]
        assert gd[1] < -0.05 and abs(gd[0]) < 1e-9  # left wheel coming down, right on the pivot axis
        u_L = rho_L / np.linalg.norm(rho_L)
        before = S.angular_momentum_about(y, p, tuple(u_L))
        after_y, mode = S.impact(y, S.RIGHT_ONLY, S.LEFT, p, NO_OBSTACLE)
        assert mode == S.LEFT_ONLY  # the rocking passes to the left wheel
        assert S.angular_momentum_about(after_y, p, tuple(u_L)) == pytest.approx(before, rel=1e-12, abs=1e-14)
        if v == 0.0:  # no hand velocity, no hand work: the impact cannot add kinetic energy
            assert S.energy(after_y, p) < S.energy(y, p)


def test_energy_never_increases_without_hand_work(params):
    res = simulate_suitcase(params, 3.0, speed=0.0, x0=suitcase_initial_state(params, 0.0, lift=0.04))
    p = params.to_array()
    E = np.array([S.energy(y, p) for y in res.state])
    assert sum(e.kind == "impact" for e in res.events) >= 2
    assert np.max(np.diff(E)) < 1e-6 * params.m * params.g * 0.01
    assert E[-1] < E[0] - 0.01


def test_mirror_symmetry(params):
    left = simulate_suitcase(params, 3.0, speed=1.2, obstacle=SuitcaseObstacle(0.02, "left"))
    right = simulate_suitcase(params, 3.0, speed=1.2, obstacle=SuitcaseObstacle(0.02, "right"))
    np.testing.assert_allclose(right.phi, -left.phi, atol=1e-9)
    np.testing.assert_allclose(right.psi, -left.psi, atol=1e-9)
    np.testing.assert_allclose(right.normal_forces, left.normal_forces[:, ::-1], atol=1e-6)
    assert [(e.kind, e.wheel) for e in right.events] == [
        (e.kind, {"left": "right", "right": "left"}.get(e.wheel)) for e in left.events]


def test_determinism(params):
    a = simulate_suitcase(params, 2.0, speed=1.3, obstacle=SuitcaseObstacle(0.03))
    b = simulate_suitcase(params, 2.0, speed=1.3, obstacle=SuitcaseObstacle(0.03))
    np.testing.assert_array_equal(a.state, b.state)
    assert a.events == b.events


def test_events_are_located_inside_the_step(params):
    """Event times do not move with the grid: halving dt changes them by far less than dt."""
    x0 = suitcase_initial_state(params, 1.0, lift=0.03)
    runs = [simulate_suitcase(params, 1.0, speed=1.0, dt=dt, x0=x0) for dt in (2e-3, 1e-3)]
    times = [[e.time for e in r.events if e.kind == "impact"] for r in runs]
    assert len(times[0]) >= 3 and len(times[0]) == len(times[1])
    np.testing.assert_allclose(times[0], times[1], atol=1e-8)
    assert all(abs(t / 1e-3 - round(t / 1e-3)) > 1e-3 for t in times[1])  # not on grid points
    # over the obstacle (kinks, sliding) the event times converge with the step
    over = [simulate_suitcase(params, 0.8, speed=1.0, dt=dt, obstacle=SuitcaseObstacle(0.03)) for dt in (5e-4, 2.5e-4)]
    times = [[e.time for e in r.events if e.kind == "impact"] for r in over]
    np.testing.assert_allclose(times[0], times[1], atol=1e-6)


def test_overturn_is_reported_with_finite_histories(params):
    res = simulate_suitcase(params, 3.0, speed=3.0, obstacle=SuitcaseObstacle(0.03))
    assert res.status == "overturned" and 0 < res.status_time < 3
    assert res.events[-1].kind == "overturn"
    assert np.all(np.isfinite(res.state))


def test_basin_shrinks_with_speed(params):
    speeds = [0.5, 1.25, 1.5, 2.0, 3.0]
    d_crit = [critical_obstacle(params, v, tol=1e-3) for v in speeds]
    assert all(a >= b for a, b in zip(d_crit, d_crit[1:])), d_crit
    assert d_crit[0] > 3 * d_crit[-1]


def test_towing_acceleration_is_integrated(params):
    res = simulate_suitcase(params, 1.0, speed=SpeedProfile(1.0, 0.5))
    assert res.state[-1, 8] == pytest.approx(1.5, rel=1e-12)
    assert res.state[-1, 7] == pytest.approx(1.0 + 0.25, rel=1e-12)


def test_bad_input_names_the_field(params):
    with pytest.raises(ValueError, match=r"SuitcaseParams\.H"):
        SuitcaseParams(H=1.2)
    with pytest.raises(ValueError, match=r"SuitcaseParams\.restitution"):
        SuitcaseParams(restitution=1.5)
    with pytest.raises(ValueError, match="diameter must be below"):
        simulate_suitcase(params, 1.0, obstacle=SuitcaseObstacle(0.07))
    with pytest.raises(ValueError, match="t_end"):
        simulate_suitcase(params, -1.0)


def test_impact_reduces_to_housner_in_the_planar_limit():
    """A very long handle makes the hand-to-wheel axes parallel edges: the spatial impact law must
    approach Housner's planar ratio omega+/omega- = 1 - 2 m b^2 / I_P (docs/suitcase.md#physical-scaling-and-housner-restitution)."""
    m, b, f, Tx = 10.0, 0.17, 0.25, 0.3
    ratios = []
    for l in (50.0, 400.0):
        params = SuitcaseParams(m=m, l=l, b=b, e=0.0, f=f, H=0.5, theta_x=Tx, theta_y=0.4, theta_z=0.4)
        p = params.to_array()
        y = suitcase_initial_state(params, 0.0)
        R = np.array(S.rotation(y[:4])).reshape(3, 3)
        rho_R, rho_L = (R @ np.array(S.body_points(p)[k]) for k in (0, 1))
        u_R = rho_R / np.linalg.norm(rho_R)
        y[4:7] = 1.0 * u_R
        if S.geometry(y, p, NO_OBSTACLE)[6][1] > 0:
            y[4:7] = -y[4:7]
        after, mode = S.impact(y, S.RIGHT_ONLY, S.LEFT, p, NO_OBSTACLE)
        ratios.append(np.linalg.norm(after[4:7]) / np.linalg.norm(y[4:7]))
    I_P = Tx + m * (b**2 + f**2)  # about the edge
    housner = 1 - 2 * m * b**2 / I_P
    assert abs(ratios[1] - housner) < abs(ratios[0] - housner) + 1e-12  # converging
    assert ratios[1] == pytest.approx(housner, rel=1e-3)


def test_restitution_makes_the_landing_wheel_bounce(params):
    x0 = suitcase_initial_state(params, 0.0, lift=0.03)
    inelastic = simulate_suitcase(params, 2.0, speed=0.0, x0=x0)
    bouncy = simulate_suitcase(params.replace(restitution=0.5), 2.0, speed=0.0, x0=x0)
    assert sum(e.kind == "impact" for e in bouncy.events) > sum(e.kind == "impact" for e in inelastic.events)
    p = params.to_array()
    E = np.array([S.energy(y, p) for y in bouncy.state])
    assert np.max(np.diff(E)) < 1e-6 and bouncy.status == "ok"
