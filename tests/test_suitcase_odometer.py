"""SuitcaseSpeed's odometer (``observe_distance``), the baseline that uses it, ``careful_then_fast``, and its
twin without the odometer, ``dead_reckoning``, which sums the observed speed instead.

Without the odometer no observation tells whether the bump is still ahead (the suitcase rolls
straight and level before it and after it), so a policy without memory cannot know when it may
speed up; the odometer adds the distance walked and nothing else.
"""

import gymnasium as gym
import numpy as np
import pytest

import trailer_gym  # noqa: F401
from trailer_gym.rl.baselines import (CarefulThenFast, CarefulUntilRocked, DeadReckoning, make_baseline,
                                      search_careful_pace, search_careful_until_rocked)

SUITCASE = "trailer_gym/SuitcaseSpeed-v0"


# the realistic id without noise: with noise the odometer's own draw shifts the others' noise stream
@pytest.mark.parametrize("env_id, kwargs", [(SUITCASE, {}), ("trailer_gym/SuitcaseSpeedRealistic-v0",
                                                              {"sensor_noise": 0.0})])
def test_the_odometer_appends_one_entry_and_changes_nothing_else(env_id, kwargs):
    plain, odo = gym.make(env_id, **kwargs), gym.make(env_id, observe_distance=True, **kwargs)
    assert odo.unwrapped.task.obs_names == (*plain.unwrapped.task.obs_names, "distance")
    assert odo.observation_space.shape == (plain.observation_space.shape[0] + 1,)
    rng = np.random.default_rng(3)
    for seed in (5, 6):
        (o1, _), (o2, _) = plain.reset(seed=seed), odo.reset(seed=seed)
        for _ in range(120):
            np.testing.assert_array_equal(o2[:-1], o1)
            a = rng.uniform(-1, 1, 1).astype(np.float32)
            o1, r1, t1, _, _ = plain.step(a)
            o2, r2, t2, _, _ = odo.step(a)
            assert r1 == r2 and t1 == t2
            if t1:
                break


def test_the_odometer_reads_the_distance_walked():
    env = gym.make(SUITCASE, observe_distance=True)
    obs, _ = env.reset(seed=0, options={"d0": 0.0, "v_des": 1.2, "v0": 1.2})
    assert obs[-1] == 0.0
    for _ in range(20):  # no bump, no action: 1.2 m/s held for 20 x 0.05 s
        obs, *_ = env.step(np.zeros(1, np.float32))
    assert obs[-1] * 10.0 == pytest.approx(1.2, rel=1e-6)  # scaled by 10 m
    for _ in range(20):  # full acceleration: +1 m/s^2 over a step up to v_des + 0.5 m/s, reached after 10 steps
        obs, *_ = env.step(np.ones(1, np.float32))
    speed = [min(1.2 + 0.05 * k, 1.7) for k in range(21)]  # at the step ends; linear within a step
    expected = 1.2 + sum((speed[k - 1] + speed[k]) / 2 * 0.05 for k in range(1, 21))
    assert obs[-1] * 10.0 == pytest.approx(expected, rel=1e-6)


def test_careful_then_fast_needs_the_odometer():
    with pytest.raises(ValueError, match="needs observation 'distance'"):
        env = gym.make(SUITCASE)
        obs, _ = env.reset(seed=0)
        make_baseline("careful_then_fast", env, SUITCASE).predict(obs)


def test_careful_then_fast_walks_carefully_past_the_farthest_bump_then_at_top_speed():
    env = gym.make(SUITCASE, observe_distance=True)
    ctl = make_baseline("careful_then_fast", env, SUITCASE)
    assert ctl.past == 2.0  # the default obstacle_distance reaches 2 m
    obs, _ = env.reset(seed=0, options={"d0": 0.02, "distance": 2.0, "v_des": 1.5})
    task, state, speeds, walked = env.unwrapped.task, None, [], []
    for _ in range(400):
        action, state = ctl.predict(obs, state)
        obs, _, terminated, truncated, _ = env.step(action)
        speeds.append(task.Y[0, 8])
        walked.append(obs[-1] * 10.0)
        if terminated or truncated:
            break
    speeds, walked = np.array(speeds), np.array(walked)
    assert not terminated
    slowed = np.argmax(speeds <= 1.1)  # it brakes from 1.5 m/s first, before the bump
    assert walked[slowed] < 2.0 and speeds[slowed:][walked[slowed:] < 2.0].max() <= 1.1
    assert speeds[-1] == pytest.approx(2.0)  # then v_des + speed_margin


def test_careful_then_fast_paces_at_the_best_of_its_tuning_grid():
    best, results = search_careful_pace(grid=(1.0, 1.1, 1.2))
    assert best == CarefulThenFast.__init__.__defaults__[0] == 1.1
    assert results[1.1][1] < results[1.2][1]  # faster tips more cases over


def test_dead_reckoning_sums_the_speed_to_the_odometer_reading_and_acts_as_careful_then_fast():
    plain, odo = gym.make(SUITCASE), gym.make(SUITCASE, observe_distance=True)
    reckon, sighted = make_baseline("dead_reckoning", plain, SUITCASE), make_baseline("careful_then_fast", odo, SUITCASE)
    for seed in range(4):
        (o1, _), (o2, _) = plain.reset(seed=seed), odo.reset(seed=seed)
        s1 = s2 = None
        for _ in range(400):
            a1, s1 = reckon.predict(o1, s1, episode_start=np.array([s1 is None]))
            a2, s2 = sighted.predict(o2, s2)
            assert s1[0, 1] == pytest.approx(o2[-1] * 10.0, abs=1e-5)  # float32 observations; the odometer reads the hand x
            np.testing.assert_array_equal(a1, a2)
            o1, _, t1, tr1, _ = plain.step(a1)
            o2, _, t2, tr2, _ = odo.step(a2)
            if t1 or tr1:
                break
        assert s1[0, 1] > 2.0 and s1[0, 0] == 1.0  # it walked past the farthest bump and sped up


def test_dead_reckoning_restarts_its_sum_at_an_episode_start():
    env = gym.make(SUITCASE)
    ctl = DeadReckoning(env.unwrapped.task)
    obs, _ = env.reset(seed=0, options={"d0": 0.0, "v0": 1.0, "v_des": 1.0})
    _, state = ctl.predict(obs)
    for _ in range(10):
        obs, *_ = env.step(np.zeros(1, np.float32))
        _, state = ctl.predict(obs, state, episode_start=np.array([False]))
    assert state[0, 1] == pytest.approx(0.5)  # 10 steps of 0.05 s at 1 m/s
    _, state = ctl.predict(obs, state, episode_start=np.array([True]))
    assert state[0, 1] == 0.0


def test_careful_until_rocked_is_dead_reckoning_while_the_case_has_not_rocked():
    env = gym.make(SUITCASE)
    rocked = make_baseline("careful_until_rocked", env, SUITCASE)
    reckon = make_baseline("dead_reckoning", env, SUITCASE)
    obs, _ = env.reset(seed=2, options={"d0": 0.0, "v0": 1.6, "v_des": 1.5})  # no bump: nothing to feel
    s1 = s2 = None
    for _ in range(400):
        a1, s1 = rocked.predict(obs, s1)
        a2, s2 = reckon.predict(obs, s2)
        np.testing.assert_array_equal(a1, a2)
        obs, _, term, trunc, _ = env.step(a1)
        if term or trunc:
            break
    assert s1[0, 3] == 0.0 and s1[0, 0] == 1.0  # never rocked; sped up past the farthest bump as dead_reckoning


def test_careful_until_rocked_speeds_up_once_a_felt_bump_has_calmed_before_the_farthest_bump():
    env = gym.make(SUITCASE)
    ctl = CarefulUntilRocked(env.unwrapped.task)
    obs, _ = env.reset(seed=0, options={"d0": 0.01, "distance": 0.4, "v0": 1.0, "v_des": 1.5})
    state, latched_at, rocking = None, None, 0.0
    for _ in range(400):
        action, state = ctl.predict(obs, state)
        omega_x = abs(ctl.col(ctl.raw(obs[None]), "omega_x")[0])  # [rad/s], unscaled as the rule reads it
        rocking = max(rocking, omega_x)
        if latched_at is None and state[0, 0] == 1.0:
            latched_at = state[0, 1]
            assert omega_x < ctl.calm  # calm when it speeds up
        obs, _, term, trunc, _ = env.step(action)
        assert not term
        if trunc:
            break
    assert rocking > ctl.rocked and state[0, 3] == 1.0  # the 1 cm bump rocked it and it remembered
    assert latched_at is not None and 0.4 < latched_at < ctl.past  # fast after the bump, before 2 m


def test_careful_until_rocked_tuned_is_searched_on_training_seeds_and_a_looser_calm_scores_more():
    with pytest.raises(ValueError, match="training block"):
        search_careful_until_rocked(SUITCASE, seeds=[10_000])
    best, results = search_careful_until_rocked(SUITCASE, paces=(1.1,), calms=(0.3, 1.5))
    # agents/results/README.md: seeds 0-31, 1.1 m/s: calm 0.3 rad/s 468.8 / 2 failures, calm 1.5: 471.8 / 2
    assert best == (1.1, 1.5)
    assert results[(1.1, 0.3)] == (pytest.approx(468.77, abs=0.01), 2)
    assert results[(1.1, 1.5)] == (pytest.approx(471.79, abs=0.01), 2)


@pytest.mark.slow
@pytest.mark.parametrize("env_id, pace, calm", [(SUITCASE, 1.1, 1.5), ("trailer_gym/SuitcaseSpeedRealistic-v0", 1.3, 2.0)])
def test_careful_until_rocked_tuned_takes_the_pair_its_whole_grid_chose_on_the_nominal_case(env_id, pace, calm):
    # agents/results/README.md (Baseline tuning); the realistic id's drawn cases are not what it is tuned on
    env = gym.make(env_id)
    ctl = make_baseline("careful_until_rocked_tuned", env, env_id)
    assert isinstance(ctl, CarefulUntilRocked) and (ctl.target, ctl.calm) == (pace, calm)
    assert ctl.name == f"careful_until_rocked_tuned ({pace:g} m/s, calm {calm:g} rad/s)"
