"""The benchmark's fair baselines: what they read, and what they achieve on fixed seeds (fast)."""

import gymnasium as gym
import numpy as np
import pytest

import trailer_gym  # noqa: F401
from trailer_gym.rl import protocol
from trailer_gym.registration import ENVS
from trailer_gym.rl.baselines import (BASELINE_NAMES, DEFAULT_BASELINES, KNOWS, LQRDamper, SkyhookDamper, SwayControl,
                                      make_baseline, nominal_env_kwargs, search_constant_damper)
from trailer_gym.rl.evaluation import rollout
from trailer_gym.rl.metrics import episode_metrics

SPEED, DAMPER = "trailer_gym/TrailerSpeed-v0", "trailer_gym/TrailerHitchDamper-v0"
FAILING = [4, 9, 10, 13, 14, 17]  # training seeds where holding the speed ("none") fails on TrailerSpeed-v0


def test_every_baseline_says_what_it_knows():
    assert set(KNOWS) == BASELINE_NAMES
    assert "TRUE vehicle" in KNOWS["lqr_oracle"] and "nominal" in KNOWS["lqr_nominal"]


def test_lqr_nominal_ignores_the_episode_vehicle_and_the_oracle_reads_it():
    venv = gym.make_vec(DAMPER, num_envs=3, vectorization_mode="vector_entry_point", domain_randomization=True)
    venv.reset(seed=[1, 2, 3])
    assert not np.allclose(venv.task.params[0], venv.task.params[1])  # the episodes' vehicles differ
    nominal, oracle = make_baseline("lqr_nominal", venv), make_baseline("lqr_oracle", venv)
    g_nom = [nominal.gain(i, 20.0) for i in range(3)]
    g_orc = [oracle.gain(i, 20.0) for i in range(3)]
    np.testing.assert_array_equal(g_nom[0], g_nom[1])
    np.testing.assert_array_equal(g_nom[0], g_nom[2])
    assert not np.allclose(g_orc[0], g_orc[1]) and not np.allclose(g_orc[1], g_orc[2])
    # the public name "lqr" is the oracle
    lqr = make_baseline("lqr", venv)
    assert isinstance(lqr, LQRDamper) and not lqr.nominal and lqr.name == "lqr"
    np.testing.assert_allclose(lqr.gain(1, 20.0), g_orc[1])
    a, _ = lqr.predict(venv.task.observe())
    assert a.shape == (3, 1) and np.all(np.abs(a) <= 1)


@pytest.mark.parametrize("obs_mode", ["full", "sensors"])
def test_sway_control_ends_snaking_without_failures_and_faster_than_brake(obs_mode):
    kw = {"obs_mode": obs_mode}
    runs = {spec: rollout(SPEED, spec, FAILING, env_kwargs=kw) for spec in ("none", "brake", "sway_control")}
    assert isinstance(runs["sway_control"][1], SwayControl)
    assert runs["none"][0].failed.all()
    assert not runs["sway_control"][0].failed.any() and not runs["brake"][0].failed.any()
    speed = {k: episode_metrics(ro)["mean_speed"].mean() for k, (ro, _) in runs.items()}
    assert speed["sway_control"] > speed["brake"], speed  # measured: 6.73 vs 6.44 m/s here (seeds 0-31: 10.2 vs 7.8)
    psi_end = np.degrees(np.abs(runs["sway_control"][0].hist["psi"][-100:])).max()
    assert psi_end < 3.0  # no sustained snaking over the last 5 s


def test_sway_control_state_and_arguments():
    env = gym.make(SPEED, obs_mode="sensors")
    task = env.unwrapped.task
    ctl = SwayControl(task)
    names, scales = task.obs_names, np.array([task.SCALES[n] for n in task.obs_names])

    def obs(psi_d, v=20.0):
        raw = np.zeros(len(names))
        raw[names.index("psi_d")], raw[names.index("v")], raw[names.index("v_des")] = psi_d, v, 20.0
        return (raw / scales).astype(np.float32)

    a, s = ctl.predict(obs(0.0))
    assert a[0] == 0.0
    a, s = ctl.predict(obs(0.1), s)
    assert a[0] == pytest.approx(-4.0 / task.config.max_brake)  # braking at 4 m/s^2
    for _ in range(10):
        a, s = ctl.predict(obs(0.0), s)
    assert a[0] < 0  # the 1.5 s window still holds the peak
    for _ in range(30):
        a, s = ctl.predict(obs(0.0, 15.0), s)
    assert a[0] > 0  # calm window: back towards v_des
    a, s = ctl.predict(obs(0.0), s, episode_start=np.array([True]))
    assert s[0, 0] == 0 and s[0, 1:].max() == 0
    with pytest.raises(ValueError, match="decel must lie in"):
        SwayControl(task, decel=7.0)
    with pytest.raises(ValueError, match="off must be below"):
        SwayControl(task, on=0.05, off=0.06)


def test_skyhook_stays_within_the_damper_range_and_beats_no_damping():
    seeds = [0, 1, 2, 3, 4, 5]
    venv = gym.make_vec(DAMPER, num_envs=len(seeds), vectorization_mode="vector_entry_point")
    cfg = venv.task.config
    rets = {}
    for spec in ("skyhook", "groundhook", "constant:0"):
        ro, ctl = rollout(DAMPER, spec, seeds)
        c1 = ro.hist["c1"][ro.hist["alive"]]
        assert np.all(c1 >= cfg.c1_min - 1e-9) and np.all(c1 <= cfg.c1_max + 1e-9), spec
        rets[spec] = ro.returns
    assert isinstance(make_baseline("skyhook", venv), SkyhookDamper)
    assert np.all(rets["skyhook"] > rets["constant:0"]) and np.all(rets["groundhook"] > rets["constant:0"])
    with pytest.raises(ValueError, match="needs observation 'u_d'"):
        SkyhookDamper(gym.make(DAMPER, obs_mode="sensors").unwrapped.task)


def test_best_constant_is_tuned_on_training_seeds_of_the_nominal_vehicle():
    assert not set(protocol.TUNING_SEEDS) & set(protocol.TEST_SEEDS)
    assert not set(protocol.TUNING_SEEDS) & set(protocol.VALIDATION_SEEDS)
    assert set(protocol.TUNING_SEEDS) <= set(protocol.TRAIN_SEEDS)
    with pytest.raises(ValueError, match="training block"):
        search_constant_damper(seeds=[protocol.TEST_SEEDS[0]])
    env = gym.make(DAMPER, domain_randomization=True, obs_mode="sensors")
    kw = nominal_env_kwargs(env.unwrapped.task)
    assert kw["domain_randomization"] is False and kw["obs_mode"] == "sensors" and "control" not in kw
    best, table = search_constant_damper(seeds=[0, 1], grid=[0.0, 4000.0], **kw)
    assert best == 4000.0 and table[4000.0] > table[0.0]


@pytest.mark.parametrize("env_id", sorted(ENVS))
def test_every_registered_id_has_default_baselines_that_run_on_it(env_id):
    # evaluate.py and the demo fall back on these when no controller is named
    env = gym.make(env_id)
    obs, _ = env.reset(seed=0)
    for name in DEFAULT_BASELINES[env_id]:
        if name in ("best_constant", "careful_until_rocked_tuned"):  # their searches are tested on their own
            assert "nominal" in KNOWS[name]
            continue
        action, _ = make_baseline(name, env, env_id).predict(obs)
        assert env.action_space.contains(action), (env_id, name)


def test_sway_control_growth_is_sway_control_when_any_envelope_counts_as_growing():
    """At ratio 0 every sway above the threshold "grows", so the rule is sway_control step for step; at its
    ratio 1 it brakes less on some episodes."""
    from trailer_gym.rl.baselines import SwayControlGrowth

    env_id, seeds = "trailer_gym/TrailerSpeedRealistic-v0", list(range(10_000, 10_008))
    rule, _ = rollout(env_id, "sway_control", seeds)
    venv = gym.make_vec(env_id, num_envs=len(seeds), vectorization_mode="vector_entry_point")
    at_zero = rollout(env_id, "", seeds, controller=SwayControlGrowth(venv.task, ratio=0.0))[0].returns
    np.testing.assert_array_equal(at_zero, rule.returns)
    growth = rollout(env_id, "sway_control_growth", seeds)[0].returns
    assert (growth != rule.returns).sum() >= 4
