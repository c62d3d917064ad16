"""What a new user meets first: result accessors and status words, env help texts and specs, the CLIs'
--help and error messages, loading a committed agent with plain SB3, the evaluation's intervals,
resuming a run in place, and the package's import rules."""

from __future__ import annotations

import ast
import collections
import dataclasses
import inspect
import os
import pydoc
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import trailer_gym as tg
from trailer_gym.trailer import kernel as core
from trailer_gym.common.status import ALIASES, Status
from trailer_gym.suitcase import spatial as S

ROOT = Path(__file__).resolve().parent.parent
IDS = ["trailer_gym/TrailerSpeed-v0", "trailer_gym/TrailerHitchDamper-v0", "trailer_gym/SuitcaseSpeed-v0"]


def _env() -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT), OMP_NUM_THREADS="1")
    env.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
    return env


# ---------------------------------------------------------------------------------------- results
def test_simulation_result_names_its_columns_and_has_a_compact_repr():
    res = tg.simulate(tg.TrailerParams(), 0.5, dt=1e-3, x0=tg.initial_state(20.0, phi=0.05, psi_d=0.01))
    for k, name in enumerate(("psi", "theta", "phi", "u")):
        np.testing.assert_array_equal(getattr(res, name), res.q[:, k])
        np.testing.assert_array_equal(getattr(res, name + "_d"), res.qd[:, k])
    assert res.phi[0] == pytest.approx(0.05) and res.psi_d[0] == pytest.approx(0.01)  # not just any column
    text = repr(res)
    assert text == f"SimulationResult({len(res.t)} records, t = 0..0.5 s, status='ok')", text
    assert "array" not in text and len(text) < 100
    bad = tg.simulate(tg.TrailerParams(), 5.0, dt=1e-3, x0=tg.initial_state(20.0, phi=1.3))
    assert bad.status == "rolled_over" and "status='rolled_over' at " in repr(bad)


def test_trailer_and_suitcase_share_status_words_and_old_words_still_work():
    shared = set(core.STATUS_NAMES) & set(S.STATUS_NAMES)
    assert shared == {"ok", "rolled_over", "diverged"}
    assert not set(ALIASES) & (set(core.STATUS_NAMES) | set(S.STATUS_NAMES))  # old words are aliases only
    res = tg.simulate_suitcase(tg.SuitcaseParams(), 3.0, speed=3.0, obstacle=tg.SuitcaseObstacle(0.03))
    assert isinstance(res.status, Status) and str(res.status) == "rolled_over" and res.overturned
    assert res.status == "overturned" and res.status == "tipped_over" and res.status != "ok"  # the former words
    assert "overturned" == res.status and res.status in ("overturned",)
    assert "status='rolled_over'" in repr(res) and "events]" in repr(res)
    env = gym.make("trailer_gym/SuitcaseSpeed-v0")
    env.reset(seed=0, options={"v0": 2.0, "v_des": 2.0, "d0": 0.03, "distance": 0.3})
    for _ in range(100):
        _, _, term, _, info = env.step(np.array([0.0], np.float32))
        if term:
            break
    assert term and info["termination_cause"] == "rolled_over" and info["termination_cause"] == "tipped_over"


# ---------------------------------------------------------------------------------------- env help and specs
@pytest.mark.parametrize("env_id", IDS)
def test_help_of_each_env_lists_every_config_field(env_id):
    env = gym.make(env_id)
    cls = type(env.unwrapped)
    text = pydoc.render_doc(cls, renderer=pydoc.plaintext)
    section = text[text.index("## Config fields"):]
    fields = [f.name for f in dataclasses.fields(env.unwrapped.config) if f.name != "control"]
    assert len(fields) > 15
    for name in fields:
        assert f"| `{name}` |" in section, name
    sig = inspect.signature(cls)
    assert set(fields) <= set(sig.parameters) and "kwargs" not in sig.parameters
    assert sig.parameters["desired_speed"].default == env.unwrapped.config.desired_speed  # the env's own default
    vec = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point")
    vec_text = pydoc.render_doc(type(vec), renderer=pydoc.plaintext)
    assert all(f"| `{name}` |" in vec_text for name in fields)


def test_damper_help_shows_the_damper_defaults():
    text = gym.make("trailer_gym/TrailerHitchDamper-v0").unwrapped.__doc__
    assert "| `desired_speed` | `Range(12.0, 26.0)` |" in text and "| `hitch_force_ref` | `500.0` |" in text


@pytest.mark.parametrize("env_id", IDS)
def test_env_specs_state_the_true_observation_bounds(env_id):
    env = gym.make(env_id)
    low, high = float(env.observation_space.low.min()), float(env.observation_space.high.max())
    assert np.isfinite([low, high]).all() and low == -high
    section = type(env.unwrapped).__doc__.split("## Observation space")[1].split("##")[0]
    assert "inf" not in section
    if not env_id.endswith("Damper-v0"):  # the damper spec refers to TrailerSpeed-v0's
        assert f"`Box({low:g}, {high:g}, (k,), float32)`" in section
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)


# ---------------------------------------------------------------------------------------- CLIs
def test_snapshots_help_creates_no_folder(tmp_path):
    res = subprocess.run([sys.executable, "-m", "trailer_gym.envs.snapshots", "--help"], cwd=tmp_path, env=_env(),
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and "usage:" in res.stdout and "directory" in res.stdout
    assert list(tmp_path.iterdir()) == []


def test_calibration_help_does_not_calibrate(tmp_path):
    res = subprocess.run([sys.executable, "-m", "trailer_gym.trailer.calibration", "--help"], cwd=tmp_path, env=_env(),
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and "usage:" in res.stdout and "theta_x =" not in res.stdout
    bad = subprocess.run([sys.executable, "-m", "trailer_gym.trailer.calibration", "--bogus"], cwd=tmp_path, env=_env(),
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "unrecognized arguments: --bogus" in bad.stderr


def test_derivation_without_sympy_names_the_extra(tmp_path):
    block = ("import sys, runpy; sys.modules['sympy'] = None; sys.argv = ['x', '--check']; "
             "runpy.run_module('trailer_gym.trailer.derivation', run_name='__main__')")
    res = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, env=_env(), capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 2, res.stderr[-2000:]
    assert "[derive]" in res.stderr and "sympy" in res.stderr and "Traceback" not in res.stderr


# ---------------------------------------------------------------------------------------- agents
sb3 = pytest.importorskip("stable_baselines3")
from trailer_gym.rl import evaluation, metrics, runs, training  # noqa: E402

TRAINED = ROOT / "agents" / "trained"


def test_evaluate_refuses_an_obs_mode_the_model_was_not_trained_for(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        evaluation.main(["--env", "TrailerSpeed-v0", "--model", str(TRAINED / "TrailerSpeed-v0"), "--episodes", "1",
                         "--no-plots", "--out", str(tmp_path), "--env-kwargs", "{obs_mode: sensors}"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "obs_mode 'full'" in err and "'sensors'" in err and "(10,)" in err, err
    with pytest.raises(SystemExit) as exc:  # the suitcase's odometer: one more entry
        evaluation.main(["--env", "SuitcaseSpeed-v0", "--model", str(TRAINED / "SuitcaseSpeed-v0"), "--episodes", "1",
                         "--no-plots", "--out", str(tmp_path), "--env-kwargs", "{observe_distance: true}"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "observe_distance False" in err and "observe_distance True" in err, err
    with pytest.raises(SystemExit):
        evaluation.main(["--env", "SuitcaseSpeed-v0", "--model", str(TRAINED / "TrailerSpeed-v0"), "--episodes", "1",
                         "--no-plots", "--out", str(tmp_path)])
    assert "trained on trailer_gym/TrailerSpeed-v0" in capsys.readouterr().err


def test_unknown_baseline_lists_the_valid_names(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        evaluation.main(["--env", "TrailerSpeed-v0", "--model", "brakes", "--episodes", "1", "--no-plots",
                         "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "'brakes'" in err
    for name in ("none", "brake", "best_constant", "on_off", "lqr", "slow", "careful", "constant:"):
        assert name in err
    from trailer_gym.rl.baselines import make_baseline

    with pytest.raises(ValueError, match="valid: best_constant, brake"):
        make_baseline("brakes", gym.make("trailer_gym/TrailerSpeed-v0"))


@pytest.mark.parametrize("parser", [training.build_parser, evaluation.build_parser])
def test_help_shows_defaults_and_baselines(parser):
    text = parser().format_help()
    assert "(default: " in text
    if parser is evaluation.build_parser:
        assert "(default: 32)" in text and "(default: 20000)" in text and "on_off" in text and "careful" in text
    else:
        assert "(default: 1)" in text and "ppo" in text and "--fresh-replay-buffer" in text


def test_console_scripts_name_callables_returning_an_exit_status(capsys):
    import importlib
    import tomllib

    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert {"trailer-gym-train", "trailer-gym-evaluate", "trailer-gym-report"} <= set(scripts)
    for target in scripts.values():
        module, _, name = target.partition(":")
        assert callable(getattr(importlib.import_module(module), name)), target
    from trailer_gym.rl import cli

    with pytest.raises(SystemExit) as exc:  # --demo goes to the demo's own parser, not training's
        cli.train(["--demo", "--help"])
    assert exc.value.code == 0 and "train.py --demo" in capsys.readouterr().out


def test_a_committed_agent_loads_with_plain_sb3():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    run = TRAINED / "TrailerSpeed-v0"
    venv = VecNormalize.load(str(run / "best_vecnormalize.pkl"),
                             DummyVecEnv([lambda: gym.make("trailer_gym/TrailerSpeed-v0")]))
    venv.training, venv.norm_reward = False, False
    model = PPO.load(str(run / "best_model.zip"), device="cpu")
    venv.seed(20000)
    obs = venv.reset()
    ours = evaluation.ModelController(run)
    actions = []
    for _ in range(5):
        action, _ = model.predict(obs, deterministic=True)
        raw = venv.get_original_obs()
        np.testing.assert_allclose(ours.predict(raw)[0], action, rtol=1e-5, atol=1e-6)  # same as evaluate.py
        obs, reward, done, info = venv.step(action)
        assert np.isfinite(reward).all() and not done.any()
        actions.append(float(action[0, 0]))
    assert np.abs(obs).max() < 10 and len(set(actions)) > 1  # normalised, and the policy does react


def test_rates_get_wilson_intervals_and_the_table_shows_them(tmp_path):
    lo_hi = metrics.rate_ci(np.zeros(32))
    assert lo_hi[:2] == (0.0, 0.0) and 0.10 < lo_hi[2] < 0.11 and lo_hi[3] == 32  # t would give 0 +- 0
    m, lo, hi, n = metrics.rate_ci(np.r_[np.ones(5), np.zeros(27)])
    assert m == pytest.approx(5 / 32) and lo == pytest.approx(0.0686, abs=1e-4) and hi == pytest.approx(0.3175, abs=1e-4)
    outcomes = {c: np.r_[np.ones(5), np.zeros(27)] for c in metrics.COLUMNS}
    text = metrics.write_table({"x": outcomes}, tmp_path, "t", "|a|")
    assert "15.6 [6.9, 32]" in text and "Wilson" in text
    csv_text = (tmp_path / "results.csv").read_text()
    assert "failure_rate_ci95_low,failure_rate_ci95_high" in csv_text and ",0.15625,0.0686442" in csv_text


def test_success_map_cells_are_centred_on_the_grid():
    assert evaluation.cell_extent(np.array([15.0, 18.0, 21.0]), np.array([5.0, 10.0])) == [13.5, 22.5, 2.5, 12.5]
    assert "success:" in metrics.SUCCESS_DEFINITION and "3 deg" in metrics.SUCCESS_DEFINITION


def test_training_summary_reads_the_evaluations(tmp_path):
    assert "none ran" in runs.evaluation_summary(tmp_path, "trailer_gym/TrailerSpeed-v0")
    np.savez(tmp_path / "evaluations.npz", timesteps=np.array([100, 200]), results=np.array([[1.0, 3.0], [5.0, 5.0]]),
             ep_lengths=np.array([[10, 10], [20, 20]]))
    text = runs.evaluation_summary(tmp_path, "trailer_gym/TrailerSpeed-v0")
    assert "last at step 200: return 5 +- 0" in text and "best at step 200" in text and "evaluate.py" in text


TINY_SAC = {"learning_starts": 32, "batch_size": 16, "train_freq": 1, "gradient_steps": 1, "buffer_size": 5000,
            "policy_kwargs": "dict(net_arch=[8])"}


def test_resume_without_env_or_algo_continues_the_same_run(tmp_path, monkeypatch):
    monkeypatch.setattr(training, "RUNS_DIR", tmp_path / "runs")
    first = training.train("SuitcaseSpeed-v0", "sac", timesteps=64, n_envs=2, seed=3, hyperparams=TINY_SAC,
                           run_dir=tmp_path / "run", progress_bar=False, eval_freq=0, checkpoint_freq=10_000)
    before = sb3.SAC.load(str(first / "model.zip"), device="cpu")
    before.load_replay_buffer(str(first / "replay_buffer.pkl"))
    tb_before = sorted(p.name for p in (first / "tb").iterdir())
    run = training.main(["--resume", str(first), "--timesteps", "128", "--no-progress-bar"])
    assert run == first  # the same run folder, not a new one
    import yaml

    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["env_id"] == "trailer_gym/SuitcaseSpeed-v0" and config["algo"] == "sac" and config["seed"] == 3
    assert config["n_timesteps"] == 128 and config["hyperparams"]["batch_size"] == 16 and config["eval_freq"] == 0
    assert config["resumed"] == [str(first / "model.zip")]
    assert len((run / "command.txt").read_text().splitlines()) == 2
    assert sorted(p.name for p in (run / "tb").iterdir()) == tb_before  # tensorboard goes on in the same folder
    after = sb3.SAC.load(str(run / "model.zip"), device="cpu")
    after.load_replay_buffer(str(run / "replay_buffer.pkl"))
    k = before.replay_buffer.pos
    assert after.num_timesteps == 128 and after.replay_buffer.pos == k + 32
    np.testing.assert_array_equal(after.replay_buffer.observations[:k], before.replay_buffer.observations[:k])
    with pytest.raises(runs.RunError, match="trained on --env trailer_gym/SuitcaseSpeed-v0"):
        training.train("TrailerSpeed-v0", resume=run, timesteps=256, progress_bar=False)
    with pytest.raises(runs.RunError, match="--algo sac, not ppo"):
        training.train(algo="ppo", resume=run, timesteps=256, progress_bar=False)


def test_the_committed_sac_agent_needs_a_new_folder_and_a_fresh_buffer(tmp_path):
    damper = TRAINED / "TrailerHitchDamper-v0"
    with pytest.raises(runs.RunError, match="best_model.zip: pass that file"):
        training.train(resume=damper, progress_bar=False)
    with pytest.raises(runs.RunError, match="--fresh-replay-buffer"):
        training.train(resume=damper / "best_model.zip", run_dir=tmp_path / "r", progress_bar=False)
    assert not (tmp_path / "r").exists()  # refused before a folder was made


# ---------------------------------------------------------------------------------------- import rules
PACKAGES = ("trailer_gym", "agents")


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for f in (ROOT / pkg).rglob("*.py"):
            parts = list(f.relative_to(ROOT).with_suffix("").parts)
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def _import_graph():
    mods = _modules()
    graph, private = collections.defaultdict(set), []
    for name, f in mods.items():
        is_pkg = f.name == "__init__.py"
        aliases = {}
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.split(".")[0] in PACKAGES:
                        graph[name].add(a.name)
                        aliases[a.asname or a.name] = a.name
            elif isinstance(node, ast.ImportFrom):
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                target = node.module if node.level == 0 else ".".join(
                    base[: len(base) - node.level + 1] + ([node.module] if node.module else []))
                if target.split(".")[0] not in PACKAGES:
                    continue
                for a in node.names:
                    full = f"{target}.{a.name}"
                    graph[name].add(full if full in mods else target)
                    aliases[a.asname or a.name] = full
                    if a.name.startswith("_") and not a.name.startswith("__") and full not in mods:  # a module: fine
                        private.append(f"{name}: from {target} import {a.name}")
        for node in ast.walk(ast.parse(f.read_text())):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                    and node.attr.startswith("_") and not node.attr.startswith("__")):
                private.append(f"{name}: {node.value.id}.{node.attr}")
    return {k: {d for d in v if d in mods and d != k} for k, v in graph.items()}, mods, private


def test_no_module_uses_another_modules_private_names():
    _, _, private = _import_graph()
    assert not private, private


def test_the_import_graph_has_no_circles():
    graph, mods, _ = _import_graph()
    level: dict[str, int] = {}
    remaining = {m: graph.get(m, set()) for m in mods}
    while remaining:
        floor = [m for m, deps in remaining.items() if deps <= set(level)]
        if not floor:
            break
        for m in floor:
            level[m] = max((level[d] + 1 for d in remaining[m]), default=0)
            del remaining[m]
    assert not remaining, sorted(remaining)  # left over: the modules on or above a circle
    assert level["trailer_gym.common.status"] == 0 and level["trailer_gym.rl.demo"] > level["trailer_gym.rl.training"]
