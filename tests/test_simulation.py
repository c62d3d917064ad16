"""Nonlinear simulator: equilibrium, convergence order, growth rates, symmetry, batching, failures."""

import math

import numpy as np
import pytest

from conftest import random_params
from trailer_gym import Obstacle, SpeedProfile, TrailerParams, initial_state, simulate, simulate_batch
from trailer_gym.trailer import analysis
from trailer_gym.trailer import kernel as core
from trailer_gym.trailer.road import NO_OBSTACLE


@pytest.mark.parametrize("seed", range(4))
def test_rectilinear_motion_is_an_exact_equilibrium(seed):
    p = TrailerParams() if seed == 0 else random_params(np.random.default_rng(seed), rigid=seed == 3)
    x = initial_state(23.0)
    xdot, loads = core.rhs(x, 0.0, p.to_array(), NO_OBSTACLE)
    np.testing.assert_allclose(xdot[0, :8], 0.0, atol=1e-12)
    np.testing.assert_allclose(loads[0], p.static_wheel_load, rtol=1e-12)


def test_rk4_converges_with_order_four(params):
    x0 = initial_state(20.0, phi=0.02, psi=0.01, phi_d=0.05)
    final = {dt: simulate(params, 1.0, dt=dt, x0=x0, record_every=10**6).q[-1] for dt in (8e-3, 4e-3, 2e-3, 2.5e-4)}
    ref = final[2.5e-4]
    e1, e2, e3 = (np.abs(final[dt] - ref).max() for dt in (8e-3, 4e-3, 2e-3))
    orders = np.log2([e1 / e2, e2 / e3])
    assert np.all((orders > 3.6) & (orders < 4.4)), orders


def test_small_perturbation_grows_at_the_rightmost_root(params):
    """Inside the Fig. 5b window the modal amplitude of the nonlinear model grows at Re(lambda)."""
    v = 18.0
    M, C, K = analysis.linearize(params, v)
    A = analysis.state_matrix(M, C, K)
    vals, left = np.linalg.eig(A.T)  # left eigenvectors of A
    i = np.argmax(vals.real)
    w = left[:, i]
    x0 = initial_state(v, psi=1e-4, phi=1e-4)
    res = simulate(params, 40.0, x0=x0)
    z = np.abs(np.hstack([res.q, res.qd]) @ w)
    keep = res.t > 5.0
    rate = np.polyfit(res.t[keep], np.log(z[keep]), 1)[0]
    assert rate == pytest.approx(vals[i].real, abs=2e-3)
    assert vals[i].real > 0.03


def test_stable_speed_decays_at_the_rightmost_root(params):
    v = 32.0
    root = analysis.rightmost_root(params, v)
    res = simulate(params, 60.0, x0=initial_state(v, psi=1e-4, phi=1e-4), speed=v)
    amp = np.abs(res.q[:, 0])
    early, late = (res.t > 20) & (res.t < 25), (res.t > 55)
    rate = np.log(amp[late].max() / amp[early].max()) / 35.0
    assert root.real < 0 and rate == pytest.approx(root.real, abs=3e-3)


@pytest.mark.parametrize("rigid", [False, True])
def test_mirror_symmetry(params, rigid):
    p = params.replace(k1=math.inf, k=75000.0, c=200.0) if rigid else params
    x0 = initial_state(20.0, psi=0.02, phi=0.05, u=0.0 if rigid else 0.01, theta=0.01, phi_d=0.2)
    mirror = np.array([-1, 1, -1, -1, -1, 1, -1, -1, 1, 1.0])
    a = simulate(p, 5.0, x0=x0, obstacle=Obstacle(0.08, side="left"))
    b = simulate(p, 5.0, x0=x0 * mirror, obstacle=Obstacle(0.08, side="right"))
    np.testing.assert_allclose(b.q, a.q * mirror[:4], atol=1e-9)
    np.testing.assert_allclose(b.wheel_loads, a.wheel_loads[:, ::-1], rtol=1e-9, atol=1e-6)


def test_batch_equals_single(params):
    rng = np.random.default_rng(7)
    # 36 members: above PARALLEL_THRESHOLD, so the parallel kernel is compared with the serial one
    plist = [params, params.replace(k1=math.inf, k=75000.0, c=0.0)] + [random_params(rng, rigid=i % 5 == 2)
                                                                         for i in range(34)]
    x0 = np.stack([initial_state(rng.uniform(8, 30), phi=rng.uniform(-0.1, 0.1), psi=rng.uniform(-0.05, 0.05))
                   for _ in plist])
    obstacles = [None, Obstacle(0.1)] + [Obstacle(rng.uniform(0.02, 0.2), side=rng.choice(["left", "right"]),
                                                  distance=rng.uniform(1, 20)) for _ in range(34)]
    batch = simulate_batch(plist, 6.0, x0=x0, obstacle=obstacles)
    for p, x, o, b in zip(plist, x0, obstacles, batch):
        single = simulate(p, 6.0, x0=x, obstacle=o)
        assert single.status == b.status and single.status_time == b.status_time
        np.testing.assert_array_equal(single.q, b.q)
        np.testing.assert_array_equal(single.wheel_loads, b.wheel_loads)


def test_roll_over_is_detected_and_nothing_non_finite_is_returned(params):
    res = simulate(params.replace(k=20000.0), 10.0, x0=initial_state(20.0, phi=0.3, phi_d=3.0))
    assert res.status == "rolled_over" and 0 < res.status_time < 10
    assert np.all(np.isfinite(res.q)) and np.all(np.abs(res.q[:, 2]) <= math.pi / 3)
    assert res.t[-1] < res.status_time


def test_pitch_overturn_below_k_cr_is_reported(params):
    """k below eq. (14)'s k_cr: the trailer tips about its lateral axis; the run must end, not emit garbage."""
    res = simulate(params.replace(k=1000.0, c=0.0), 20.0, x0=initial_state(10.0, theta=0.01))
    assert res.status == "pitched_over"
    assert np.all(np.isfinite(res.q))


def test_non_finite_state_is_reported_as_diverged(params):
    x = initial_state(20.0)[None].copy()
    x[0, 6] = np.nan
    _, _, status, steps = core.step(x, 0.0, params.to_array(), NO_OBSTACLE, 1e-3, 5)
    assert core.STATUS_NAMES[status[0]] == "diverged" and steps[0] == 1


def test_constant_braking_pitches_the_trailer_nose_down(params):
    """Towing acceleration a enters as inertial forcing: steady pitch -m a f / (2 l^2 k - m g f)."""
    a = -2.0
    res = simulate(params, 4.0, speed=SpeedProfile(25.0, a))
    expected = -params.m * a * params.f / (2 * params.l**2 * params.k - params.m * params.g * params.f)
    assert expected > 0
    assert res.q[-1, 1] == pytest.approx(expected, rel=0.02)
    assert res.v[-1] == pytest.approx(25.0 + a * 4.0, rel=1e-12)
    assert res.s[-1] == pytest.approx(25.0 * 4.0 + a * 8.0, rel=1e-12)


def test_callable_speed_profile_equals_constant(params):
    x0 = initial_state(20.0, phi=0.02)
    a = simulate(params, 2.0, x0=x0, speed=SpeedProfile(20.0, lambda t: -1.0))
    b = simulate(params, 2.0, x0=x0, speed=SpeedProfile(20.0, -1.0))
    np.testing.assert_array_equal(a.q, b.q)


def test_obstacle_kicks_the_wheel_it_lies_under(params):
    res = simulate(params, 2.0, obstacle=Obstacle(0.1, side="left", distance=10.0), speed=20.0)
    hit = res.t[np.argmax(res.wheel_loads[:, 1])]
    assert hit == pytest.approx(10.0 / 20.0, abs=0.03)  # the left wheel meets the cylinder after 10 m
    assert res.wheel_loads[:, 1].max() > 1.5 * params.static_wheel_load
    assert np.abs(res.q[res.t < 0.45]).max() < 1e-12  # nothing moves before the hit
    assert np.min(res.q[:, 2]) < -1e-3  # left wheel pushed up: roll to the right (phi < 0 raises the left)


def test_obstacle_profile_geometry():
    ob = Obstacle(0.1, tyre_radius=0.3)
    s_c = 2 * math.sqrt(0.3 * 0.05)
    x = np.linspace(-0.3, 0.3, 6001)
    z = ob.height(x)
    assert z.max() == pytest.approx(0.1, rel=1e-6)
    assert np.all(z[np.abs(x) >= s_c] == 0.0) and np.all(z[np.abs(x) < s_c * 0.999] > 0)
    assert np.abs(np.diff(z)).max() < 1e-3  # continuous


def test_bad_parameters_name_the_field():
    with pytest.raises(ValueError, match=r"TrailerParams\.m must be a finite number in \(0, "):
        TrailerParams(m=-1.0)
    with pytest.raises(ValueError, match=r"TrailerParams\.l"):
        TrailerParams(l=float("nan"))
    with pytest.raises(ValueError, match=r"TrailerParams\.e must be in"):
        TrailerParams(e=3.5)
    with pytest.raises(ValueError, match="triangle"):
        TrailerParams(theta_x=100.0, theta_y=100.0, theta_z=5000.0)
    with pytest.raises(TypeError, match=r"TrailerParams\.k"):
        TrailerParams(k="stiff")
    with pytest.raises(ValueError, match="diameter"):
        Obstacle(0.7)
    with pytest.raises(ValueError, match="dt must be"):
        simulate(TrailerParams(), 1.0, dt=0.0)
    TrailerParams(k=500.0, k1=math.inf, c=0.0)  # unstable but possible: accepted


def test_rk4_stability_limit_separates_decay_from_blow_up(params):
    v = 1.0
    limit = analysis.rk4_stable_dt(params, v)
    x0 = initial_state(v, phi=1e-4, psi=1e-4)
    amp = {}
    for dt in (0.97 * limit, 1.3 * limit):
        x, _, status, _ = core.step(x0, 0.0, params.to_array(), NO_OBSTACLE, dt, round(20.0 / dt))
        amp[dt] = np.abs(x[0, :8]).max() if status[0] == core.OK else np.inf
    below, above = amp.values()
    # above the limit the stiff tyre mode (lambda ~ -730 1/s) grows into a spurious numerical
    # oscillation that the tyre saturation keeps finite: garbage no status flag would catch
    assert below < 1e-6 and above > 1e-3
    # simulate() subdivides such a step (below simulation.resolved_speed): it agrees with a fine run
    coarse = simulate(params, 1.0, dt=1.3 * limit, x0=x0)
    fine = simulate(params, 1.0, dt=0.1 * limit, x0=x0, record_every=13)
    assert coarse.ok and np.abs(coarse.q[:, 0]).max() > 5e-5  # the perturbation has not decayed yet
    np.testing.assert_allclose(coarse.q[-1], fine.q[-1], rtol=0, atol=0.02 * np.abs(fine.q[-1]).max())


def test_importing_the_package_loads_no_optional_dependency():
    import subprocess
    import sys

    code = ("import sys, trailer_gym, trailer_gym.trailer.analysis; "
            "bad = [m for m in ('sympy', 'matplotlib', 'torch', 'stable_baselines3', 'agents') if m in sys.modules]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)
