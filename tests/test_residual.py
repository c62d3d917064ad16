"""Residual agents (trailer_gym.rl.residual): a baseline's action plus the agent's correction."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

from trailer_gym.rl import config, evaluation  # noqa: E402
from trailer_gym.rl.baselines import make_baseline  # noqa: E402
from trailer_gym.rl.report import collect  # noqa: E402
from trailer_gym.rl.residual import ResidualAction, ResidualVecEnv  # noqa: E402
from trailer_gym.rl.residual_hyperparams import FLAGS, residual_settings  # noqa: E402
from trailer_gym.rl.runs import RunError  # noqa: E402
from trailer_gym.rl.sb3_vec_env import NativeVecEnv  # noqa: E402
from trailer_gym.rl.training import train  # noqa: E402

SPEED = "trailer_gym/TrailerSpeed-v0"
DAMPER = "trailer_gym/TrailerHitchDamper-v0"
SUITCASE = "trailer_gym/SuitcaseSpeed-v0"


@pytest.mark.parametrize("env_id, base", [(DAMPER, "lqr_nominal"), (SPEED, "sway_control")])
def test_a_zero_correction_steps_exactly_as_the_baseline_across_episode_ends(env_id, base):
    n, steps = 3, 70  # episodes of 50 steps: the second episode starts inside the run (a fresh latch)
    plain = NativeVecEnv(env_id, n, max_episode_steps=50)
    residual = ResidualVecEnv(NativeVecEnv(env_id, n, max_episode_steps=50), base, 0.5, env_id)
    baseline = make_baseline(base, plain, env_id)
    plain.seed(7)
    residual.seed(7)
    obs_p, obs_r = plain.reset(), residual.reset()
    state, start, ends = None, np.ones(n, bool), 0
    for _ in range(steps):
        action, state = baseline.predict(obs_p, state=state, episode_start=start)
        obs_p, rew_p, done_p, info_p = plain.step(action)
        obs_r, rew_r, done_r, info_r = residual.step(np.zeros((n, 1), np.float32))
        np.testing.assert_array_equal(obs_r, obs_p)
        np.testing.assert_array_equal(rew_r, rew_p)
        np.testing.assert_array_equal(done_r, done_p)
        start = done_p
        ends += int(done_p.sum())
    assert ends >= n  # every member crossed an episode end


def test_the_correction_is_scaled_added_and_clipped_to_the_action_range():
    cfg = NativeVecEnv(DAMPER, 1).venv.task.config
    span = cfg.c1_max - cfg.c1_min
    # base "none" is action -1 (c1_min): +1 at scale 0.5 -> -0.5, a quarter of the way up; scale 2 -> +1 (c1_max)
    for scale, correction, c1 in [(0.5, 1.0, cfg.c1_min + 0.25 * span), (2.0, 1.0, cfg.c1_max),
                                  (2.0, -1.0, cfg.c1_min), (1.0, 0.0, cfg.c1_min)]:
        env = ResidualVecEnv(NativeVecEnv(DAMPER, 2), "none", scale, DAMPER)
        env.seed(3)
        env.reset()
        _, _, _, infos = env.step(np.full((2, 1), correction, np.float32))
        assert [info["c1"] for info in infos] == pytest.approx([c1, c1], rel=1e-6), (scale, correction)


@pytest.mark.parametrize("hp, match", [
    ({"residual": "nope"}, "residual: must be a baseline name"),
    ({"residual": 3}, "residual: must be a baseline name"),
    ({"residual_scale": 0.5}, "residual_scale is given without residual"),
    ({"residual": "on_off", "residual_scale": 0}, r"residual_scale: must be in \(0, 2\]"),
    ({"residual": "on_off", "residual_scale": -1}, r"residual_scale: must be in \(0, 2\]"),
    ({"residual": "on_off", "residual_scale": 2.5}, r"residual_scale: must be in \(0, 2\]"),
    ({"residual": "on_off", "residual_scale": float("nan")}, r"residual_scale: must be in \(0, 2\]"),
    ({"residual": "on_off", "residual_scale": "big"}, r"residual_scale: must be in \(0, 2\]"),
    ({"residual_shield": True}, "residual_shield is given without residual"),
    ({"residual": "sway_control", "residual_shield": "false"}, "residual_shield: must be true or false"),
    ({"residual": "sway_control", "residual_shield": 1}, "residual_shield: must be true or false"),
    ({"residual_observe": True}, "residual_observe is given without residual"),
    ({"residual": "sway_control", "residual_observe": "true"}, "residual_observe: must be true or false"),
    ({"residual_until_latch": True}, "residual_until_latch is given without residual"),
    ({"residual": "brake", "residual_until_latch": "yes"}, "residual_until_latch: must be true or false"),
    ({"residual_from_rocked": True}, "residual_from_rocked is given without residual"),
    ({"residual": "careful_until_rocked", "residual_from_rocked": 0}, "residual_from_rocked: must be true or false"),
])
def test_bad_residual_hyperparameters_are_refused_by_name(hp, match):
    with pytest.raises(ValueError, match=match):
        residual_settings(hp)


def test_residual_settings_default_scale_and_absence():
    assert residual_settings({}) is None
    assert residual_settings({"residual": "on_off"}) == ("on_off", 1.0, False, False, False, False)
    assert residual_settings({"residual": "lqr_nominal", "residual_scale": "0.25"}) == ("lqr_nominal", 0.25, False,
                                                                                        False, False, False)
    assert residual_settings({"residual": "sway_control", "residual_shield": True}).shield is True
    assert residual_settings({"residual": "sway_control", "residual_observe": True}).observe is True
    assert residual_settings({"residual": "brake", "residual_until_latch": True}).until_latch is True


def test_every_residual_hyperparameter_is_kept_from_the_algorithms_arguments():
    hp = {"residual": "brake", "residual_scale": 0.5, **{flag: True for flag in FLAGS}, "gamma": 0.9}
    zoo, kwargs = config.split_hyperparams(hp, action_dim=1)
    assert set(kwargs) == {"gamma"}  # a residual key here would reach TQC(...) as an unknown argument
    assert set(hp) - {"gamma"} <= set(zoo)


def test_the_config_module_knows_the_residual_names_without_loading_stable_baselines3():
    code = ("import sys, trailer_gym.rl.config; "
            "bad = [m for m in ('torch', 'stable_baselines3', 'trailer_gym.rl.residual') if m in sys.modules]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


@pytest.mark.parametrize("key", FLAGS)
def test_each_residual_flag_reaches_its_own_switch_and_no_other(key):
    settings = residual_settings({"residual": "careful_until_rocked", key: True})  # a base that has every switch
    residual = ResidualVecEnv(NativeVecEnv(SUITCASE, 1), settings.base, settings.scale, SUITCASE,
                              **settings.switches()).residual
    seen = {"residual_shield": residual.shield, "residual_observe": residual.observe,
            "residual_until_latch": residual.until_latch, "residual_from_rocked": residual.from_rocked}
    assert seen == {flag: flag == key for flag in FLAGS}
    with pytest.raises(TypeError):  # keyword-only: two booleans cannot trade places unnoticed
        ResidualAction(residual.base, 0.5, True)


@pytest.mark.parametrize("env_id, base", [(SPEED, "sway_control"), ("trailer_gym/SuitcaseSpeed-v0", "dead_reckoning")])
def test_the_shield_keeps_the_baselines_braking_and_frees_the_rest(env_id, base):
    env = NativeVecEnv(env_id, 1)
    baseline = make_baseline(base, env, env_id)
    shielded = ResidualAction(make_baseline(base, env, env_id), 0.5, shield=True)
    free = ResidualAction(make_baseline(base, env, env_id), 0.5)
    env.seed(11)
    obs = env.reset()
    seen_brake = seen_free = False
    state = shielded_state = free_state = None
    rng = np.random.default_rng(0)
    for k in range(200):  # the rule's own actions drive the env, through its braking and its free phases
        start = np.array([k == 0])
        a, state = baseline.predict(obs, state=state, episode_start=start)
        correction = rng.uniform(-1, 1, size=(1, 1)).astype(np.float32)
        s_base, shielded_state = shielded.propose(obs, shielded_state, start)
        f_base, free_state = free.propose(obs, free_state, start)
        s_action, f_action = shielded.combine(s_base, correction), free.combine(f_base, correction)
        expected = np.clip(a + 0.5 * correction, -1, 1)
        if a[0, 0] < 0:  # braking: at least as hard as the rule, harder when the correction says so
            seen_brake = True
            assert s_action[0, 0] == pytest.approx(min(float(expected[0, 0]), float(a[0, 0])), abs=1e-6)
        else:
            seen_free = True
            assert s_action[0, 0] == pytest.approx(float(expected[0, 0]), abs=1e-6)
        np.testing.assert_allclose(f_action, expected, atol=1e-6)
        obs, _, done, _ = env.step(a)
        if done[0]:
            break
    assert seen_brake and seen_free  # both branches were exercised


@pytest.mark.parametrize("env_id, base", [(SPEED, "brake"), ("trailer_gym/SuitcaseSpeed-v0", "careful_until_rocked")])
def test_until_latch_the_correction_acts_and_once_latched_the_rule_alone(env_id, base):
    env = NativeVecEnv(env_id, 1)
    baseline = make_baseline(base, env, env_id)
    gated = ResidualAction(make_baseline(base, env, env_id), 0.5, until_latch=True)
    env.seed(5)
    obs = env.reset()
    state = gated_state = None
    latched_steps = free_steps = 0
    rng = np.random.default_rng(1)
    for k in range(400):  # the rule's own actions drive the env: it latches inside the episode
        start = np.array([k == 0])
        was_latched = state is not None and state[0, 0] > 0.5
        a, state = baseline.predict(obs, state=state, episode_start=start)
        correction = rng.uniform(-1, 1, size=(1, 1)).astype(np.float32)
        g_base, gated_state = gated.propose(obs, gated_state, start)
        action = gated.combine(g_base, correction, gated_state)
        if state[0, 0] > 0.5:  # the latch set on this observation counts already
            latched_steps += 1
            assert action[0, 0] == a[0, 0]
        else:
            free_steps += 1
            assert action[0, 0] == pytest.approx(float(np.clip(a[0, 0] + 0.5 * correction[0, 0], -1, 1)), abs=1e-6)
        assert not (was_latched and state[0, 0] < 0.5)  # a latch holds to the episode's end
        obs, _, done, _ = env.step(a)
        if done[0]:
            break
    assert latched_steps > 0 and free_steps > 0
    with pytest.raises(ValueError, match="combine needs the baseline's state"):
        gated.combine(g_base, correction)


def test_from_rocked_the_rule_alone_until_the_bump_is_felt_then_the_correction_until_the_latch():
    env = NativeVecEnv(SUITCASE, 1)
    baseline = make_baseline("careful_until_rocked", env, SUITCASE)
    gated = ResidualAction(make_baseline("careful_until_rocked", env, SUITCASE), 0.5, until_latch=True,
                           from_rocked=True)
    env.seed(5)
    env.set_options(dict(distance=0.5))  # a bump half a metre ahead: felt early, before the farthest bump
    obs = env.reset()
    state = gated_state = None
    phases = {"before": 0, "corrected": 0, "latched": 0}
    rng = np.random.default_rng(1)
    for k in range(400):  # the rule's own actions drive the env
        start = np.array([k == 0])
        a, state = baseline.predict(obs, state=state, episode_start=start)
        correction = rng.uniform(-1, 1, size=(1, 1)).astype(np.float32)
        g_base, gated_state = gated.propose(obs, gated_state, start)
        action = gated.combine(g_base, correction, gated_state)
        rocked, latched = state[0, 3] > 0.5, state[0, 0] > 0.5
        phase = "latched" if latched else ("corrected" if rocked else "before")
        phases[phase] += 1
        if phase == "corrected":
            assert action[0, 0] == pytest.approx(float(np.clip(a[0, 0] + 0.5 * correction[0, 0], -1, 1)), abs=1e-6)
        else:
            assert action[0, 0] == a[0, 0]
        obs, _, done, _ = env.step(a)
        if done[0]:
            break
    assert min(phases.values()) > 0, phases
    with pytest.raises(ValueError, match="residual_from_rocked: combine needs the baseline's state"):
        ResidualAction(gated.base, 0.5, from_rocked=True).combine(g_base, correction)


@pytest.mark.parametrize("env_id, base", [(SUITCASE, "dead_reckoning"), (DAMPER, "best_constant")])
def test_from_rocked_is_refused_over_a_rule_without_a_rocked_flag_before_a_run_folder_is_made(env_id, base, tmp_path):
    with pytest.raises(ValueError, match=f"residual_from_rocked: only over a rule that remembers the rocking "
                                         f"\\(careful_until_rocked\\), not {base}"):
        train(env_id, "sac", timesteps=128, n_envs=2, hyperparams={"residual": base, "residual_from_rocked": True},
              run_dir=tmp_path / "run", progress_bar=False, eval_freq=0)
    assert not (tmp_path / "run").exists()


def test_the_shield_is_refused_on_the_damper_before_a_run_folder_is_made(tmp_path):
    with pytest.raises(ValueError, match="residual_shield: only for the speed tasks"):
        train(DAMPER, "sac", timesteps=128, n_envs=2, hyperparams={"residual": "on_off", "residual_shield": True},
              run_dir=tmp_path / "run", progress_bar=False, eval_freq=0)
    assert not (tmp_path / "run").exists()


def test_a_residual_run_trains_and_evaluates_as_baseline_plus_its_correction(tmp_path):
    from stable_baselines3 import SAC
    from stable_baselines3.common.vec_env import VecNormalize

    hp = {"residual": "on_off", "residual_scale": 0.5, "learning_starts": 64, "batch_size": 32, "buffer_size": 1000,
          "gradient_steps": 1, "normalize": "{'norm_obs': True, 'norm_reward': False}"}
    with pytest.raises(ValueError, match="native vector env"):
        train(DAMPER, "sac", timesteps=128, n_envs=2, vec="dummy", hyperparams=hp, run_dir=tmp_path / "dummy",
              progress_bar=False, eval_freq=0)
    assert not (tmp_path / "dummy").exists()  # refused before a run folder is made
    run = train(DAMPER, "sac", timesteps=256, n_envs=2, seed=1, hyperparams=hp, run_dir=tmp_path / "run",
                progress_bar=False, eval_freq=128, eval_episodes=2)
    ctl = evaluation.ModelController(run / "model.zip")
    env = NativeVecEnv(DAMPER, 4)
    env.seed(20000)
    raw = env.reset()
    with pytest.raises(RunError, match="attach"):
        ctl.predict(raw)
    ctl.attach(env, DAMPER)
    # the same action from plain SB3 + the on-off law, written out here
    model = SAC.load(str(run / "model.zip"), device="cpu")
    stats = VecNormalize.load(str(run / "vecnormalize.pkl"), env)
    correction, _ = model.predict(stats.normalize_obs(raw), deterministic=True)
    names = list(env.venv.task.obs_names)
    u, u_d = raw[:, names.index("u")], raw[:, names.index("u_d")]
    on_off = np.where(u * u_d > 0, 1.0, -1.0)[:, None]
    action, _ = ctl.predict(raw)
    np.testing.assert_allclose(action, np.clip(on_off + 0.5 * correction, -1, 1), rtol=1e-6, atol=1e-6)
    ro, _ = evaluation.rollout(DAMPER, str(run), [20000, 20001])
    assert np.isfinite(ro.returns).all() and (ro.length > 0).all()
    summary = collect(DAMPER, f"res={run}", results=tmp_path / "results", seeds=[20000, 20001])
    written = yaml.safe_load(summary.with_suffix(".config.yml").read_text())
    assert written["kind"] == "agent" and "what its base on_off knows (observation u, u_d" in written["knows"]
    assert written["trained_config"]["hyperparams"]["residual"] == "on_off"
    # the summary keeps the run's validation score, so selection can rank the run once its folder is gone
    from trailer_gym.rl import selection
    assert written["validation_score"] == selection.validation_score(run)
    assert selection.choose([summary.with_suffix(".config.yml")], min_seeds=1).scores == {
        summary.with_suffix(".config.yml"): selection.validation_score(run)}


def test_a_tqc_residual_trains_from_its_hyperparameter_file_and_evaluates(tmp_path):
    sb3_contrib = pytest.importorskip("sb3_contrib")
    env_id = "trailer_gym/SuitcaseSpeedRealistic-v0"
    hp = {"residual": "dead_reckoning", "residual_scale": 0.5, "residual_shield": True, "learning_starts": 64,
          "batch_size": 32, "buffer_size": 1000, "gradient_steps": 1,
          "policy_kwargs": "dict(net_arch=[32, 32], n_quantiles=5)"}
    run = train(env_id, "tqc", timesteps=256, n_envs=2, seed=1, hyperparams=hp, run_dir=tmp_path / "run",
                progress_bar=False, eval_freq=128, eval_episodes=2)
    model = sb3_contrib.TQC.load(str(run / "model.zip"), device="cpu")
    # tqc.yml's settings (not TQC's defaults, 3e-4 and 0.005) reached the model, the override its critic
    assert model.learning_rate == 1e-3 and model.tau == 0.01 and model.critic.quantiles_total == 5 * 2
    assert (run / "replay_buffer.pkl").exists() and (run / "best_model.zip").exists()
    ro, ctl = evaluation.rollout(env_id, str(run), [20000, 20001])
    assert np.isfinite(ro.returns).all() and (ro.length > 0).all()
    assert ctl.residual.shield  # config.yml's residual_shield reached the evaluation
    summary = collect(env_id, f"res={run}", results=tmp_path / "results", seeds=[20000])
    assert "never braking less than its base" in yaml.safe_load(summary.with_suffix(".config.yml").read_text())["knows"]
    bare = tmp_path / "bare"  # without config.yml the algorithm is found from the file
    bare.mkdir()
    (bare / "model.zip").write_bytes((run / "model.zip").read_bytes())
    assert type(evaluation.ModelController(bare / "model.zip", unnormalized=True).model) is sb3_contrib.TQC


SUITCASE_REAL = "trailer_gym/SuitcaseSpeedRealistic-v0"


def test_an_observing_residual_sees_its_bases_action_distance_and_rocked_flag():
    n, steps = 3, 260  # episodes of 120 steps: each member starts a second one (the memory starts afresh)
    plain = NativeVecEnv(SUITCASE_REAL, n, max_episode_steps=120)
    env = ResidualVecEnv(NativeVecEnv(SUITCASE_REAL, n, max_episode_steps=120), "careful_until_rocked", 0.5,
                         SUITCASE_REAL, shield=True, observe=True)
    width = plain.observation_space.shape[0]
    assert env.observation_space.shape == (width + 4,)
    baseline = make_baseline("careful_until_rocked", plain, SUITCASE_REAL)
    names, scales = list(plain.venv.task.obs_names), baseline.scales
    dt, past = plain.venv.task.config.control_dt, plain.venv.task.config.obstacle_distance.high
    plain.seed(4)
    env.seed(4)
    obs_p, obs_r = plain.reset(), env.reset()
    state, start = None, np.ones(n, bool)
    walked, last_v, rocked = np.zeros(n), np.zeros(n), np.zeros(n, bool)  # the memory, written out here
    ends = 0
    for _ in range(steps):
        v = obs_p[:, names.index("v")] * scales[names.index("v")]
        omega_x = np.abs(obs_p[:, names.index("omega_x")] * scales[names.index("omega_x")])
        walked = np.where(start, 0.0, walked + 0.5 * (last_v + v) * dt)
        rocked = np.where(start, False, rocked) | (omega_x > 0.05)
        last_v = v
        action, state = baseline.predict(obs_p, state=state, episode_start=start)
        assert all(env.observation_space.contains(o) for o in obs_r)
        np.testing.assert_array_equal(obs_r[:, :width], obs_p)
        np.testing.assert_allclose(obs_r[:, width], action[:, 0])  # the base's action on this observation
        np.testing.assert_array_equal(obs_r[:, width + 1], state[:, 0])  # its latch
        np.testing.assert_allclose(obs_r[:, width + 2], np.clip(walked / past, 0, 2), rtol=1e-5, atol=1e-6)
        np.testing.assert_array_equal(obs_r[:, width + 3], rocked)
        obs_p, _, done_p, _ = plain.step(action)
        obs_r, _, done_r, infos = env.step(np.zeros((n, 1), np.float32))
        np.testing.assert_array_equal(done_r, done_p)
        for i in np.flatnonzero(done_r):  # SB3 stores the last observation of a timed-out episode: the same width
            assert infos[i]["terminal_observation"].shape == (width + 4,)
        start = done_p
        ends += int(done_p.sum())
    assert ends >= n and rocked.any()


TRAILER_REAL = "trailer_gym/TrailerSpeedRealistic-v0"


def test_an_observing_residual_over_sway_control_sees_its_latch_and_yaw_rate_envelopes():
    n, steps = 2, 90  # episodes of 40 steps: each member starts afresh twice (the window empties)
    plain = NativeVecEnv(TRAILER_REAL, n, max_episode_steps=40)
    env = ResidualVecEnv(NativeVecEnv(TRAILER_REAL, n, max_episode_steps=40), "sway_control", 0.5, TRAILER_REAL,
                         observe=True)
    width = plain.observation_space.shape[0]
    assert env.observation_space.shape == (width + 4,)
    baseline = make_baseline("sway_control", plain, TRAILER_REAL)
    names, scales = list(plain.venv.task.obs_names), baseline.scales
    window = round(1.5 / plain.venv.task.config.control_dt)  # sway_control's default window_s, in steps
    plain.seed(3)
    env.seed(3)
    obs_p, obs_r = plain.reset(), env.reset()
    state, start, seen = None, np.ones(n, bool), [[] for _ in range(n)]
    ends, braked, grew = 0, False, False
    for _ in range(steps):
        rate = np.abs(obs_p[:, names.index("psi_d")] * scales[names.index("psi_d")])
        for i in range(n):  # the |psi_d| of the episode's latest `window` steps, written out here
            seen[i] = ([] if start[i] else seen[i][-(window - 1):]) + [rate[i]]
        envelope = np.array([max(s) for s in seen])
        older = np.array([max(s[:-(window // 2)], default=0.0) for s in seen])  # all but the newest half window
        action, state = baseline.predict(obs_p, state=state, episode_start=start)
        assert all(env.observation_space.contains(o) for o in obs_r)
        np.testing.assert_array_equal(obs_r[:, :width], obs_p)
        np.testing.assert_allclose(obs_r[:, width], action[:, 0])
        np.testing.assert_array_equal(obs_r[:, width + 1], state[:, 0])  # braking
        np.testing.assert_allclose(obs_r[:, width + 2], np.clip(envelope / 0.05, 0, 10),  # / its default `on`
                                   rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(obs_r[:, width + 3], np.clip(older / 0.05, 0, 10), rtol=1e-5, atol=1e-6)
        grew = grew or bool((older < envelope).any())
        obs_p, _, done_p, _ = plain.step(action)
        obs_r, _, done_r, _ = env.step(np.zeros((n, 1), np.float32))
        np.testing.assert_array_equal(done_r, done_p)
        start, ends, braked = done_p, ends + int(done_p.sum()), braked or bool(state[:, 0].any())
    assert ends >= 2 * n and braked and grew  # the window was emptied, the rule braked, the halves differed


def test_an_observing_residual_run_trains_and_evaluates_on_its_wider_observation(tmp_path):
    from stable_baselines3 import SAC
    from stable_baselines3.common.vec_env import VecNormalize

    hp = {"residual": "careful_until_rocked", "residual_scale": 0.5, "residual_shield": True,
          "residual_observe": True, "residual_until_latch": True, "learning_starts": 64, "batch_size": 32,
          "buffer_size": 1000, "gradient_steps": 1, "normalize": "{'norm_obs': True, 'norm_reward': False}"}
    run = train(SUITCASE_REAL, "sac", timesteps=256, n_envs=2, seed=1, hyperparams=hp, run_dir=tmp_path / "run",
                progress_bar=False, eval_freq=128, eval_episodes=2)
    ctl = evaluation.ModelController(run / "model.zip")
    env = NativeVecEnv(SUITCASE_REAL, 2)
    with pytest.raises(RunError, match="was trained on trailer_gym/SuitcaseSpeedRealistic-v0, not"):
        ctl.attach(NativeVecEnv(SPEED, 1), SPEED)  # named before its baseline meets an env it cannot read
    ctl.attach(env, SUITCASE_REAL)  # the model's observation is wider than the env's: accepted
    env.seed(20000)
    raw = env.reset()
    model = SAC.load(str(run / "model.zip"), device="cpu")
    stats = VecNormalize.load(str(run / "vecnormalize.pkl"), ResidualVecEnv(
        NativeVecEnv(SUITCASE_REAL, 2), "careful_until_rocked", 0.5, SUITCASE_REAL, shield=True, observe=True))
    base, base_state = make_baseline("careful_until_rocked", env, SUITCASE_REAL).predict(raw)
    seen = np.concatenate([raw, base, base_state[:, :1], np.zeros((2, 2))], axis=1)  # nothing walked, not rocked
    correction, _ = model.predict(stats.normalize_obs(seen.astype(np.float32)), deterministic=True)
    action, _ = ctl.predict(raw, episode_start=np.ones(2, bool))
    np.testing.assert_allclose(action, np.minimum(np.clip(base + 0.5 * correction, -1, 1), np.where(base < 0, base, 1)),
                               rtol=1e-6, atol=1e-6)
    rule = make_baseline("careful_until_rocked", env, SUITCASE_REAL)
    obs, state, rule_state, start, latched = raw, None, None, np.ones(2, bool), 0
    for _ in range(400):  # residual_until_latch: once the rule has latched (full pace), the agent acts as it does
        action, state = ctl.predict(obs, state=state, episode_start=start)
        rule_action, rule_state = rule.predict(obs, state=rule_state, episode_start=start)
        done_latching = rule_state[:, 0] > 0.5
        np.testing.assert_array_equal(action[done_latching], rule_action[done_latching])
        latched += int(done_latching.sum())
        obs, _, done, _ = env.step(action)
        start = done
        if done.any():
            break
    assert latched > 0
    ro, _ = evaluation.rollout(SUITCASE_REAL, str(run), [20000, 20001])
    assert np.isfinite(ro.returns).all() and (ro.length > 0).all()
    summary = collect(SUITCASE_REAL, f"res={run}", results=tmp_path / "results", seeds=[20000])
    knows = yaml.safe_load(summary.with_suffix(".config.yml").read_text())["knows"]
    assert "seeing its base's action and memory" in knows and "only until it latches" in knows


def test_a_frame_stacked_residual_sees_in_evaluation_the_stack_it_trained_on(tmp_path):
    """``frame_stack`` (rl-zoo3's key): SB3's VecFrameStack below VecNormalize in training; evaluate.py's
    controller must feed the model the same stack, across episode ends (zeros before a first frame)."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.vec_env import VecFrameStack, VecNormalize

    hp = {"residual": "sway_control", "residual_scale": 0.5, "frame_stack": 3, "learning_starts": 64,
          "batch_size": 32, "buffer_size": 1000, "gradient_steps": 1,
          "normalize": "{'norm_obs': True, 'norm_reward': False}"}
    run = train(SPEED, "sac", timesteps=256, n_envs=2, seed=1, hyperparams=hp, run_dir=tmp_path / "run",
                progress_bar=False, eval_freq=128, eval_episodes=2)
    model = SAC.load(str(run / "model.zip"), device="cpu")
    n, episode = 2, 15
    width = NativeVecEnv(SPEED, 1).observation_space.shape[0]
    assert model.observation_space.shape == (3 * width,)
    trained = ResidualVecEnv(NativeVecEnv(SPEED, n, max_episode_steps=episode), "sway_control", 0.5, SPEED)
    chain = VecNormalize.load(str(run / "vecnormalize.pkl"), VecFrameStack(trained, 3))  # what the model saw
    chain.training = False
    env = NativeVecEnv(SPEED, n, max_episode_steps=episode)
    ctl = evaluation.ModelController(run / "model.zip")
    ctl.attach(env, SPEED)
    chain.seed(20000)
    env.seed(20000)
    stacked, raw = chain.reset(), env.reset()
    assert (chain.get_original_obs()[:, :2 * width] == 0).all()  # a new episode: zeros before its first frame
    state, start, ends = None, np.ones(n, bool), 0
    for _ in range(2 * episode + 5):
        action, state = ctl.predict(raw, state=state, episode_start=start)
        np.testing.assert_allclose(state.frames.stacked_obs, chain.get_original_obs(), rtol=1e-6, atol=1e-6)
        correction, _ = model.predict(stacked, deterministic=True)
        stacked, reward_c, done_c, _ = chain.step(correction)
        raw, reward, done, _ = env.step(action)
        np.testing.assert_allclose(reward, reward_c, rtol=1e-6, atol=1e-9)  # the same action, so the same step
        np.testing.assert_array_equal(done, done_c)
        start = done
        ends += int(done.sum())
    assert ends == 2 * n
    summary = collect(SPEED, f"stacked={run}", results=tmp_path / "results", seeds=[20000])
    knows = yaml.safe_load(summary.with_suffix(".config.yml").read_text())["knows"]
    assert knows.endswith("seeing its latest 3 observations side by side (frame_stack)")
