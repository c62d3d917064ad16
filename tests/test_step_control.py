"""Step control inside the trailer kernel: obstacle kinks located, lift-off refined, low speed subdivided.

A fixed RK4 step across a slope jump of the obstacle contour is first order, its error set by where
the jump falls inside the step; these tests hold the kernel to the integrator's order instead.
"""

import math

import numpy as np
import pytest

from trailer_gym import Obstacle, SpeedProfile, TrailerParams, initial_state, simulate, simulate_batch
from trailer_gym.trailer import analysis
from trailer_gym.trailer import kernel as core
from trailer_gym.trailer._generated import trailer_4dof as g4
from trailer_gym.trailer.simulation import resolved_speed

# (speed m/s, d0 m, run s) spanning the envs' range of speeds and obstacles; the wheel lifts off in each
PHASE_CASES = [(20.0, 0.10, 10.0), (27.0, 0.05, 5.0), (15.0, 0.25, 5.0)]


def _peaks(params, v, d0, t_end, dt, distances):
    runs = simulate_batch(params, t_end, dt=dt, speed=v, record_every=1,
                          obstacle=[Obstacle(d0, side="left", distance=d) for d in distances])
    assert all(r.ok for r in runs)
    return np.array([[np.abs(r.q[:, 2]).max(), np.abs(r.q[:, 0]).max()] for r in runs])  # peak roll, peak yaw


@pytest.mark.parametrize("v, d0, t_end", PHASE_CASES)
def test_obstacle_response_does_not_depend_on_where_the_kink_falls_in_the_step(params, v, d0, t_end):
    """8 obstacle positions across one step v dt: peak roll and yaw at 2.5 and 1 ms vs a 0.05 ms run."""
    for dt in (2.5e-3, 1e-3):
        distances = 5.0 + np.arange(8) / 8 * v * dt
        peaks = _peaks(params, v, d0, t_end, dt, distances)
        converged = _peaks(params, v, d0, t_end, 5e-5, distances)
        assert np.abs(peaks / converged - 1).max() < 1e-3, (dt, peaks / converged - 1)  # issue bound: 1 %
        spread = (peaks.max(axis=0) - peaks.min(axis=0)) / peaks.mean(axis=0)
        assert spread.max() < 5e-4, (dt, spread)  # issue bound: 0.5 %


def test_error_after_an_obstacle_hit_falls_at_fourth_order():
    """No wheel lifts (c = 1000 N s/m: the strut follows the contour), so the only non-smooth points
    are the contour's kinks: with them located the step is RK4 again, order 4 from 5 to 0.625 ms."""
    p = TrailerParams(c=1000.0)
    run = dict(t_end=3.0, speed=15.0, obstacle=Obstacle(0.02, side="left", distance=5.0))
    ref = simulate(p, dt=2.5e-5, record_every=1000, **run)
    assert ref.wheel_loads.min() > 0.3 * p.static_wheel_load  # both wheels stay down
    assert np.abs(ref.q[:, 2]).max() > 1e-3  # and the hit rocks the trailer
    dts = np.array([5e-3, 2.5e-3, 1.25e-3, 6.25e-4])
    errors = [np.abs(simulate(p, dt=dt, record_every=10**6, **run).q[-1] - ref.q[-1]).max() for dt in dts]
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert 3.6 < slope < 4.4, (slope, errors)


def test_contact_partial_velocities_are_the_gradient_of_the_contact_velocity():
    """On the obstacle's slope the road height is z(X(q, s)), so d(v_T)/d(q_dot) includes the slope
    term; the generated partial velocities J_tyre must equal d(v_lat)/d(q_dot) of the same code with
    the road rate zd = z' dX/dt, at random states (v_lat is affine in q_dot: differences are exact)."""
    rng = np.random.default_rng(3)
    out = g4.EOM_TERMS_OUTPUTS
    p = TrailerParams()
    kin = [getattr(p, n) for n in g4.EOM_TERMS_ARGS[-10:]]
    for _ in range(20):
        q = rng.uniform(-0.3, 0.3, 3)
        trig = [f(x) for x in q for f in (math.sin, math.cos)]
        slopes = rng.uniform(-1.5, 1.5, 2)
        v, z = rng.uniform(2, 30), rng.uniform(0.0, 0.1, 2)

        def terms(qd):
            tops = g4.strut_tops(*trig, *qd[:3], v, p.l, p.b)
            zd = slopes * np.array([tops[1], tops[3]])  # road rate under each moving read-out point
            return dict(zip(out, g4.eom_terms(*trig, *qd, v, 0.0, z[0], zd[0], slopes[0], z[1], zd[1], slopes[1], *kin)))

        qd0 = rng.uniform(-1, 1, 4)
        base = terms(qd0)
        for k in range(4):
            bumped = terms(qd0 + np.eye(4)[k])
            for w in ("R", "L"):
                gradient = bumped[f"v_lat_{w}"] - base[f"v_lat_{w}"]
                assert gradient == pytest.approx(base[f"J_tyre{k}_{w}"], rel=1e-9, abs=1e-12)


def test_braking_to_walking_pace_stays_resolved(params):
    """dt = 1 and 2.5 ms are above the RK4 limit below ~0.3 and ~0.7 m/s: the kernel subdivides there.
    Brake from 10 to 0.2 m/s, then hold: the yaw history matches a 0.025 ms run (unguarded: 41 %, 308 %)."""
    x0 = initial_state(10.0, psi=0.02, phi=0.01)
    profile = SpeedProfile(10.0, lambda t: -4.0 if t < 2.45 - 1e-9 else 0.0)
    ref = simulate(params, 5.0, dt=2.5e-5, x0=x0, speed=profile, record_every=400)
    slow = ref.t > 2.45
    for dt in (1e-3, 2.5e-3):
        assert dt > analysis.rk4_stable_dt(params, 0.2)
        res = simulate(params, 5.0, dt=dt, x0=x0, speed=profile)
        assert res.ok and res.v[-1] == pytest.approx(0.2)
        error = np.abs(res.q[:, 0] - ref.q[:, 0])[slow].max() / np.abs(ref.q[slow, 0]).max()
        assert error < 1e-5, (dt, error)


def test_resolved_speed_puts_the_step_a_safety_factor_below_the_rk4_limit(params):
    for dt in (1e-3, 2.5e-3, 1e-2):
        v = resolved_speed(params, dt)
        assert analysis.rk4_stable_dt(params, v) == pytest.approx(2.0 * dt, rel=0.02)
    with pytest.raises(ValueError, match="dt must be <="):
        resolved_speed(params, 1.0)


def test_a_speed_profile_through_zero_stops_the_run(params):
    res = simulate(params, 5.0, dt=1e-3, speed=SpeedProfile(2.0, -1.0))
    assert res.status == "stopped"
    assert res.status_time == pytest.approx(2.0, abs=2e-3)
    assert np.all(res.v > 0) and res.t[-1] < res.status_time  # records end at the last moving state
    x, _, status, _ = core.step(initial_state(0.5), -1.0, params.to_array(), core_no_obstacle(), 1e-3, 1000)
    assert core.STATUS_NAMES[status[0]] == "stopped" and np.isfinite(x).all()


def core_no_obstacle():
    from trailer_gym.trailer.road import NO_OBSTACLE

    return NO_OBSTACLE


def test_env_refuses_a_substep_above_the_rk4_limit_at_its_lowest_speed():
    from trailer_gym.envs.trailer_task import TrailerTaskConfig

    with pytest.raises(ValueError, match=r"control_dt / substeps .* lowest reachable speed 5.0 m/s.*substeps"):
        TrailerTaskConfig(substeps=1)
    TrailerTaskConfig(substeps=4)  # 12.5 ms is below the 19 ms limit at 5 m/s


def test_records_are_written_inside_the_kernel_and_match_the_raw_kernel(params):
    x0 = initial_state(20.0, phi=0.02)
    obstacle = Obstacle(0.1, side="right", distance=3.0)
    res = simulate(params, 1.234, dt=1e-3, x0=x0, obstacle=obstacle, record_every=100)
    assert res.t.tolist() == pytest.approx([0.0] + [0.1 * k for k in range(1, 13)] + [1.234])
    x, loads, _, _ = core.step(x0, 0.0, params.to_array(), obstacle.to_array(params.l), 1e-3, 1234)
    np.testing.assert_array_equal(res.q[-1], x[0, :4])
    np.testing.assert_array_equal(res.wheel_loads[-1], loads[0])
    np.testing.assert_array_equal(res.q[0], x0[:4])


def test_x0_speed_and_speed_argument_must_agree(params):
    with pytest.raises(ValueError, match=r"x0's speed entry .* disagrees with speed's v0 = 20.0"):
        simulate(params, 1.0, x0=initial_state(15.0), speed=20.0)
    assert simulate(params, 0.1, x0=initial_state(15.0)).v[-1] == 15.0  # speed=None: x0's speed
    assert simulate(params, 0.1).v[-1] == 20.0
