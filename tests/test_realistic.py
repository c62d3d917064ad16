"""The realistic variants: an unknown vehicle per episode, noisy sensors, a lagged actuator."""

import math

import gymnasium as gym
import numpy as np
import pytest

import trailer_gym  # noqa: F401
from trailer_gym.envs import suitcase as suitcase_env
from trailer_gym.envs import trailer_task
from trailer_gym.suitcase.params import SUITCASE_RANGES, SuitcaseParams, randomized_suitcase
from trailer_gym.trailer.analysis import rightmost_root
from trailer_gym.trailer.params import PARAM_NAMES, TrailerParams

REALISTIC = ["trailer_gym/TrailerSpeedRealistic-v0", "trailer_gym/TrailerHitchDamperRealistic-v0",
             "trailer_gym/SuitcaseSpeedRealistic-v0"]
OFF = dict(sensor_noise=0.0, actuator_lag=0.0, domain_randomization=False, obs_mode="full")


def _rollout(env, seed, actions):
    obs = [env.reset(seed=seed)[0]]
    for a in actions:
        o, r, term, trunc, _ = env.step(a)
        obs.append(o)
        if term or trunc:
            break
    return np.array(obs)


@pytest.mark.parametrize("env_id", REALISTIC)
def test_switched_off_the_variant_is_the_v0_env_bit_for_bit(env_id):
    actions = np.random.default_rng(1).uniform(-1, 1, (150, 1)).astype(np.float32)
    variant = _rollout(gym.make(env_id, **OFF), 7, actions)
    v0 = _rollout(gym.make(env_id.replace("Realistic", "")), 7, actions)
    assert np.array_equal(variant, v0)


@pytest.mark.parametrize("env_id", REALISTIC)
def test_noise_never_shifts_the_episode_draws(env_id):
    quiet, noisy = gym.make(env_id, sensor_noise=0.0), gym.make(env_id)
    for seed in (0, 1, 2):
        quiet.reset(seed=seed)
        noisy.reset(seed=seed)
        assert quiet.unwrapped.task.episode == noisy.unwrapped.task.episode
        assert np.array_equal(quiet.unwrapped.task.params, noisy.unwrapped.task.params)


def test_sensor_noise_has_the_documented_standard_deviation():
    env = gym.make("trailer_gym/TrailerSpeedRealistic-v0", actuator_lag=0.0)
    env.reset(seed=0, options={"d0": 0.0})  # no obstacle: the trailer runs straight, the sensors read noise
    names = env.unwrapped.task.obs_names
    obs = np.array([env.step(np.zeros(1, np.float32))[0] for _ in range(799)])
    scales = trailer_task.TrailerTask.SCALES
    documented = {"psi_d": 0.002, "phi_d": 0.002, "a_lat": 0.05, "psi": 0.003}  # the env spec's [rad/s, m/s^2, rad]
    for name, expected in documented.items():
        column = obs[:, names.index(name)] * scales[name]
        assert abs(column.mean()) < 4 * expected / math.sqrt(len(column))  # zero mean
        assert column.std() == pytest.approx(expected, rel=0.1)


def test_a_lagged_drive_follows_the_first_order_response_exactly():
    tau, u = 0.15, 2.0  # the realistic speed variant's lag; action +1 = max_accel = 2 m/s^2
    env = gym.make("trailer_gym/TrailerSpeedRealistic-v0", sensor_noise=0.0, domain_randomization=False)
    env.reset(seed=0, options={"d0": 0.0, "v0": 15.0, "v_des": 27.0})
    dt = env.unwrapped.config.control_dt
    for n in range(1, 21):
        env.step(np.ones(1, np.float32))
        t = n * dt
        v = 15.0 + u * t - u * tau * (1.0 - math.exp(-t / tau))  # integral of u (1 - exp(-t / tau))
        assert env.unwrapped.task.x[0, 9] == pytest.approx(v, abs=1e-12)


def test_a_lagged_damper_applies_the_mean_of_its_response():
    tau = 0.03
    env = gym.make("trailer_gym/TrailerHitchDamperRealistic-v0", sensor_noise=0.0)
    env.reset(seed=0)
    cfg = env.unwrapped.config
    dt, decay = cfg.control_dt, math.exp(-cfg.control_dt / tau)
    state = cfg.c1_min
    for _ in range(3):
        env.step(np.ones(1, np.float32))
        mean = cfg.c1_max + (state - cfg.c1_max) * tau / dt * (1.0 - decay)
        state = cfg.c1_max + (state - cfg.c1_max) * decay
        assert env.unwrapped.task.params[0, 9] == pytest.approx(mean, rel=1e-12)


def test_the_vehicle_is_drawn_per_episode():
    env = gym.make("trailer_gym/TrailerSpeedRealistic-v0")
    masses = set()
    for seed in range(5):
        env.reset(seed=seed)
        masses.add(float(env.unwrapped.task.params[0, 5]))
    assert len(masses) == 5


def test_random_suitcases_stay_in_their_ranges_and_are_valid():
    rng = np.random.default_rng(0)
    for _ in range(200):
        case = randomized_suitcase(SuitcaseParams(), rng)  # SuitcaseParams validates every draw
        assert SUITCASE_RANGES["m"][0] <= case.m <= SUITCASE_RANGES["m"][1]
        assert SUITCASE_RANGES["H"][0] <= case.H <= SUITCASE_RANGES["H"][1] < case.l


def test_the_suitcase_variant_observes_its_acceleration():
    env = gym.make("trailer_gym/SuitcaseSpeedRealistic-v0", sensor_noise=0.0)
    env.reset(seed=0)
    names = env.unwrapped.task.obs_names
    obs = env.step(np.ones(1, np.float32))[0]
    accel = env.unwrapped.task.accel[0]
    assert accel > 0 and obs[names.index("accel")] == pytest.approx(accel / suitcase_env.SuitcaseTask.SCALES["accel"])


@pytest.mark.parametrize("env_id", REALISTIC)
@pytest.mark.parametrize("kwargs, error, words", [
    ({"sensor_noise": -1.0}, ValueError, "sensor_noise"),
    ({"sensor_noise": float("nan")}, ValueError, "sensor_noise"),
    ({"actuator_lag": -0.1}, ValueError, "actuator_lag"),
    ({"actuator_lag": "slow"}, TypeError, "actuator_lag"),
    ({"domain_randomization": 1}, TypeError, "domain_randomization"),
])
def test_bad_realism_settings_are_refused_by_name(env_id, kwargs, error, words):
    with pytest.raises(error, match=words):
        gym.make(env_id, **kwargs)



DAMPER_REAL = "trailer_gym/TrailerHitchDamperRealistic-v0"


def _constant_damper_return(env, seed: int, c1: float) -> float:
    from trailer_gym.rl.baselines import make_baseline

    obs, _ = env.reset(seed=seed)
    ctl, state, total = make_baseline(f"constant:{c1:g}", env, DAMPER_REAL), None, 0.0
    for _ in range(2000):
        action, state = ctl.predict(obs, state)
        obs, reward, terminated, truncated, _ = env.step(action)
        total += reward
        if terminated or truncated:
            return total
    raise AssertionError("the episode did not end")


def test_a_drawn_trailer_the_rk4_substep_cannot_integrate_is_redrawn():
    """Validation episode 10085 first drew a light trailer whose stiffest mode at c1_max lies outside RK4's
    stability region at the id's 2.5 ms substep (limit 2.35 ms at 12 m/s): held at c1_max it returned
    -9223 (at 40 substeps, the same vehicle: -2.6), numerical garbage with no termination."""
    env = gym.make(DAMPER_REAL)
    config = env.unwrapped.config
    env.reset(seed=10085)
    drawn = TrailerParams(**dict(zip(PARAM_NAMES, env.unwrapped.task.params[0].tolist())))
    assert config.rk4_unstable(drawn) is None
    assert _constant_damper_return(env, 10085, config.c1_max) > -100.0


def test_a_drawn_trailer_that_the_substep_integrates_keeps_its_episode():
    # the committed test-block rows of the constant damper at c1_max were drawn before the redraw existed
    import csv
    from pathlib import Path

    env = gym.make(DAMPER_REAL)
    for seed in (20000, 20001, 20002):
        env.reset(seed=seed)
        assert env.unwrapped.config.rk4_unstable(TrailerParams(**dict(zip(
            PARAM_NAMES, env.unwrapped.task.params[0].tolist())))) is None
    rows = Path(__file__).parents[1] / "agents/results/TrailerHitchDamperRealistic-v0/on_off/0.csv"
    committed = {int(r["seed"]): float(r["return"]) for r in csv.DictReader(rows.open())}
    from trailer_gym.rl.evaluation import rollout

    ro, _ = rollout(DAMPER_REAL, "on_off", [20000, 20001, 20002])
    np.testing.assert_allclose(ro.returns, [committed[s] for s in (20000, 20001, 20002)], rtol=1e-9)


@pytest.mark.parametrize("env_id", REALISTIC[:2])
def test_realistic_trailers_are_roadworthy(env_id):
    env = gym.make(env_id)
    config = env.unwrapped.config
    for seed in range(8):
        env.reset(seed=seed)
        drawn = TrailerParams(**dict(zip(PARAM_NAMES, env.unwrapped.task.params[0].tolist())))
        vehicle = drawn.replace(c1=config.vehicle.c1)  # the damper task starts its own damper at c1_min
        assert rightmost_root(vehicle, config.min_speed).real < 0
