"""agents/: the SB3 adapter, the baselines, train.py / evaluate.py smoke runs, determinism (fast)."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

import trailer_gym as tg  # noqa: E402
from trailer_gym.rl.baselines import BrakeOnSway, LQRDamper, damper_model, lqr_gain, make_baseline  # noqa: E402
from trailer_gym.rl.sb3_vec_env import NativeVecEnv  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SPEED = "trailer_gym/TrailerSpeed-v0"
DAMPER = "trailer_gym/TrailerHitchDamper-v0"


# ------------------------------------------------------------------------------------ adapter
def _pair(env_id: str, n: int, max_steps: int):
    native = NativeVecEnv(env_id, n, max_episode_steps=max_steps)
    dummy = DummyVecEnv([lambda: gym.make(env_id, max_episode_steps=max_steps) for _ in range(n)])
    return native, dummy


def test_adapter_matches_dummy_vec_env_with_staggered_episode_ends():
    n = 4
    native, dummy = _pair(SPEED, n, 40)
    opts = [{"perturbation": {"phi": p, "phi_d": pd}} for p, pd in [(0.3, 1.5), (0.3, 2.5), (0.0, 0.0), (0.3, 3.0)]]
    for env in (native, dummy):
        env.seed(7)
        env.set_options(opts)  # members roll over at different steps, then truncate out of phase
    o1, o2 = native.reset(), dummy.reset()
    np.testing.assert_array_equal(o1, o2)
    assert native.reset_infos[0].keys() == dummy.reset_infos[0].keys()
    rng = np.random.default_rng(0)
    ends = {"terminated": set(), "truncated": set()}
    for t in range(100):
        act = rng.uniform(0, 1, (n, 1)).astype(np.float32)
        native.step_async(act)
        dummy.step_async(act)
        o1, r1, d1, i1 = native.step_wait()
        o2, r2, d2, i2 = dummy.step_wait()
        assert o1.dtype == o2.dtype and r1.dtype == r2.dtype and d1.dtype == d2.dtype
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(d1, d2)
        np.testing.assert_allclose(r1, r2, rtol=1e-6)
        assert len(i1) == n
        for k in range(n):
            assert set(i1[k]) == set(i2[k])
            for key in i1[k]:
                if key == "terminal_observation":
                    np.testing.assert_array_equal(i1[k][key], i2[k][key])
                else:
                    assert i1[k][key] == i2[k][key], (t, k, key)
            if d1[k]:
                ends["truncated" if i1[k]["TimeLimit.truncated"] else "terminated"].add(t)
    assert len(ends["terminated"]) >= 2 and len(ends["truncated"]) >= 2  # staggered ends of both kinds
    native.close()
    dummy.close()


def test_adapter_terminal_observation_is_the_true_final_obs_and_seed_semantics():
    env = NativeVecEnv(SPEED, 2, max_episode_steps=5)
    env.seed(3)
    first = env.reset()
    env.seed(3)
    np.testing.assert_array_equal(env.reset(), first)  # seed() applies to the next reset only
    again = env.reset()  # unseeded: the member streams continue
    assert not np.array_equal(again, first)
    single = gym.make(SPEED, max_episode_steps=5)
    obs, _ = single.reset(seed=11)
    env.seed(11)
    env.reset()
    for t in range(5):
        obs_s, *_ = single.step(np.zeros(1, np.float32))
        o, r, d, infos = env.step(np.zeros((2, 1), np.float32))
    assert d.all() and all(i["TimeLimit.truncated"] for i in infos)
    np.testing.assert_array_equal(infos[0]["terminal_observation"], obs_s)
    assert not np.array_equal(o[0], obs_s)  # the returned obs already starts the next episode
    assert env.get_attr("render_mode") == [None, None]
    assert env.env_is_wrapped(gym.Wrapper) == [False, False]


# ------------------------------------------------------------------------------------ baselines
def test_lqr_stabilises_the_linear_model_in_the_unstable_window():
    p = tg.TrailerParams(c1=0.0)
    for v in (10.5, 14.0, 18.0, 22.0, 25.5):
        A, B = damper_model(p, v)
        assert np.linalg.eigvals(A).real.max() > 0  # open loop: snaking
        K = lqr_gain(p, v)
        assert np.linalg.eigvals(A - B @ K).real.max() < 0


def test_lqr_damper_is_semi_active():
    env = gym.make(DAMPER)
    env.reset(seed=0)
    ctl = LQRDamper(env.unwrapped.task)
    names = env.unwrapped.task.obs_names
    scales = np.array([env.unwrapped.task.SCALES[n] for n in names])
    raw = np.zeros(len(names))
    raw[names.index("v")], raw[names.index("v_des")] = 20.0, 20.0
    raw[names.index("u")], raw[names.index("u_d")] = 0.01, 0.2  # moving away from the centre
    a, _ = ctl.predict((raw / scales).astype(np.float32))
    assert a.shape == (1,) and -1.0 <= a[0] <= 1.0
    x = np.array([0, 0, 0.01, 0, 0, 0.2])
    F = -ctl.gain(0, 20.0) @ x
    c1 = (a[0] + 1) / 2 * 20000
    if F * 0.2 < 0:
        assert c1 == pytest.approx(np.clip(-F / 0.2, 0, 20000), rel=1e-4, abs=1.0)
    else:
        assert a[0] == -1.0


def test_brake_rule_brakes_on_yaw_rate_oscillation():
    env = gym.make(SPEED)
    task = env.unwrapped.task
    rule = make_baseline("brake", env)
    assert isinstance(rule, BrakeOnSway)
    names = task.obs_names
    scales = np.array([task.SCALES[n] for n in names])

    def obs(psi_d, v):
        raw = np.zeros(len(names))
        raw[names.index("psi_d")], raw[names.index("v")], raw[names.index("v_des")] = psi_d, v, 20.0
        return (raw / scales).astype(np.float32)

    batch = np.stack([obs(0.01, 20.0), obs(0.08, 20.0), obs(-0.08, 20.0), obs(0.08, 5.5)])
    a, state = rule.predict(batch)
    np.testing.assert_array_equal(a[:, 0], [0.0, -1.0, -1.0, 0.0])  # below 6 m/s: hold
    a, state = rule.predict(np.stack([obs(0.0, 20.0)] * 4), state)  # latched: keeps braking while v > 6
    np.testing.assert_array_equal(a[:, 0], [0.0, -1.0, -1.0, -1.0])
    a, state = rule.predict(np.stack([obs(0.0, 20.0)] * 4), state, episode_start=np.ones(4, bool))
    np.testing.assert_array_equal(a[:, 0], 0.0)  # a new episode clears the latch


# ------------------------------------------------------------------------------------ train / evaluate
def _run(args, timeout=120):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    res = subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-4000:]
    return res.stdout


def test_train_smoke_then_evaluate(tmp_path):
    run = tmp_path / "run"
    _run(["train.py", "--env", "TrailerSpeed-v0", "--algo", "ppo", "--timesteps", "512", "--n-envs", "2",
          "--hyperparams", "n_steps=128", "batch_size=64", "n_epochs=2", "--eval-freq", "256", "--eval-episodes", "2",
          "--checkpoint-freq", "256", "--run-dir", str(run), "--no-progress-bar", "--seed", "1"])
    for name in ("config.yml", "command.txt", "model.zip", "vecnormalize.pkl", "best_model.zip",
                 "best_vecnormalize.pkl", "evaluations.npz"):
        assert (run / name).exists(), name
    assert list((run / "checkpoints").glob("rl_model_*_steps.zip"))
    assert list((run / "checkpoints").glob("rl_model_vecnormalize_*_steps.pkl"))
    assert list((run / "tb").rglob("events.out.tfevents.*"))
    assert "TrailerSpeed-v0" in (run / "command.txt").read_text()
    out = tmp_path / "eval"
    text = _run(["evaluate.py", "--env", "TrailerSpeed-v0", "--model", str(run), "brake", "--episodes", "2",
                 "--out", str(out), "--map-grid", "2x2", "--map-reps", "1"])
    assert "brake" in text and "run" in text
    for name in ("results.md", "results.csv", "time_histories.png", "success_map.png"):
        assert (out / name).exists(), name
    # resume from a checkpoint
    ckpt = sorted((run / "checkpoints").glob("rl_model_[0-9]*_steps.zip"))[0]
    _run(["train.py", "--timesteps", "768", "--n-envs", "2", "--hyperparams", "n_steps=128", "batch_size=64",
          "n_epochs=1", "--eval-freq", "0", "--resume", str(ckpt), "--run-dir", str(tmp_path / "resumed"),
          "--no-progress-bar"])
    assert (tmp_path / "resumed" / "model.zip").exists()


def test_seeded_training_is_deterministic(tmp_path):
    from trailer_gym.rl.training import train

    params = []
    for k in range(2):
        run = train(SPEED, "ppo", timesteps=256, n_envs=2, seed=5, hyperparams={"n_steps": 128, "batch_size": 64,
                    "n_epochs": 2}, run_dir=tmp_path / f"r{k}", progress_bar=False, eval_freq=0)
        from stable_baselines3 import PPO

        params.append(PPO.load(str(run / "model.zip")).policy.state_dict())
    for key in params[0]:
        np.testing.assert_array_equal(params[0][key].numpy(), params[1][key].numpy(), err_msg=key)


def test_rl_zoo3_train_accepts_the_hyperparameter_file(tmp_path):
    # find, don't import: importing rl_zoo3 patches gymnasium's TimeLimit for the whole process
    if importlib.util.find_spec("rl_zoo3") is None:
        pytest.skip("rl_zoo3 is not installed")
    _run(["-m", "rl_zoo3.train", "--algo", "ppo", "--env", SPEED, "--gym-packages", "trailer_gym", "-conf",
          "agents/hyperparams/ppo.yml", "-n", "512", "--eval-freq", "-1", "-f", str(tmp_path), "-params",
          "n_envs:2", "n_steps:128", "batch_size:64", "n_epochs:1"])
    assert list(tmp_path.rglob("*.zip"))


@pytest.mark.slow
def test_a_recurrent_policy_trains_and_evaluates_on_a_sensor_variant(tmp_path):
    run = tmp_path / "run"
    _run(["train.py", "--env", "TrailerSpeedRealistic-v0", "--algo", "recurrent_ppo", "--timesteps", "512",
          "--n-envs", "2", "--hyperparams", "n_steps=128", "batch_size=64", "n_epochs=1", "--eval-freq", "256",
          "--eval-episodes", "2", "--run-dir", str(run), "--no-progress-bar", "--seed", "1"])
    assert (run / "best_model.zip").exists() and "recurrent_ppo" in (run / "config.yml").read_text()
    text = _run(["evaluate.py", "--env", "TrailerSpeedRealistic-v0", "--model", str(run), "sway_control",
                 "--episodes", "2", "--out", str(tmp_path / "eval"), "--map-grid", "2x2", "--map-reps", "1"])
    assert "sway_control" in text and "run" in text
