"""train.py / evaluate.py input hardening: bad command-line values, hyperparameters and baseline names
are refused where they enter (a usage error naming the option or key and its range), before a run or
output folder is made, never a traceback or a silently clipped / truncated value later."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")
pytest.importorskip("torch")

from trailer_gym.rl import config, evaluation, training  # noqa: E402
from trailer_gym.rl.baselines import make_baseline  # noqa: E402
from trailer_gym.rl.paths import HYPERPARAMS_DIR  # noqa: E402

SPEED = "trailer_gym/TrailerSpeed-v0"
DAMPER = "trailer_gym/TrailerHitchDamper-v0"
TINY_PPO = {"n_steps": 32, "batch_size": 32, "n_epochs": 1, "policy_kwargs": "dict(net_arch=[16])"}
C1_RANGE = r"c1 must be a finite number in \[0\.0, 20000\.0\] N s/m \(the env's c1_min, c1_max\), got "


# ---------------------------------------------------------------------------------------- constant:<c1>
@pytest.mark.parametrize("env_id, env_kwargs, name, match", [
    (SPEED, {}, "constant:5000", r"constant:<c1> sets the hitch damper's c1, the action of the damper tasks"),
    (DAMPER, {}, "constant:-5", C1_RANGE + r"-5\.0"),  # clipped to 0 by the env before, labelled -5
    (DAMPER, {}, "constant:1e12", C1_RANGE + r"1000000000000\.0"),  # clipped to 20000 before
    (DAMPER, {}, "constant:nan", C1_RANGE + "nan"),  # "action must be finite" at the first step before
    (DAMPER, {}, "constant:inf", C1_RANGE + "inf"),
    (DAMPER, {}, "constant:abc", C1_RANGE + "'abc'"),  # "could not convert string to float" before
    (DAMPER, {}, "constant:", C1_RANGE + "''"),
    (DAMPER, {"c1_max": 5000.0}, "constant:6000", r"c1 must be a finite number in \[0\.0, 5000\.0\] N s/m"),
])
def test_a_constant_damper_outside_the_envs_range_or_task_is_refused(env_id, env_kwargs, name, match):
    env = gym.make(env_id, **env_kwargs)
    with pytest.raises(ValueError, match=match):
        make_baseline(name, env, env_id)


@pytest.mark.parametrize("name, c1", [("constant:0", 0.0), ("constant:5000", 5000.0), ("constant:2e4", 20000.0)])
def test_a_constant_damper_inside_the_range_keeps_its_c1_and_label(name, c1):
    ctl = make_baseline(name, gym.make(DAMPER), DAMPER)
    assert ctl.c1 == c1 and ctl.name == f"constant:{c1:g}"


@pytest.mark.parametrize("env_id, name, match", [
    (SPEED, "constant:5000", r"residual='constant:5000': constant:<c1> sets the hitch damper's c1"),
    (DAMPER, "constant:-5", r"residual='constant:-5': constant:<c1>: " + C1_RANGE + r"-5\.0"),
    (DAMPER, "constant:abc", r"residual='constant:abc': constant:<c1>: " + C1_RANGE + "'abc'"),
])
def test_a_residual_over_a_bad_constant_is_refused_before_a_run_folder(env_id, name, match, tmp_path):
    with pytest.raises(ValueError, match=match):
        training.train(env_id, "ppo", timesteps=64, n_envs=2, hyperparams={**TINY_PPO, "residual": name},
                       progress_bar=False, eval_freq=0, run_dir=tmp_path / "r")
    assert not (tmp_path / "r").exists()


# ---------------------------------------------------------------------------------------- hyperparameters
@pytest.mark.parametrize("algo, key, value, match", [
    ("ppo", "n_envs", 2.7, r"hyperparameter n_envs must be an integer >= 1, got 2\.7"),  # int() -> 2 before
    ("ppo", "n_envs", "abc", r"hyperparameter n_envs must be an integer >= 1, got 'abc'"),
    ("ppo", "n_envs", True, r"hyperparameter n_envs must be an integer >= 1, got True"),
    ("ppo", "n_envs", 0, r"hyperparameter n_envs must be an integer >= 1, got 0"),
    ("ppo", "n_timesteps", "abc", r"hyperparameter n_timesteps must be an integer >= 1, got 'abc'"),
    ("ppo", "n_timesteps", 100.5, r"hyperparameter n_timesteps must be an integer >= 1, got 100\.5"),
    ("ppo", "n_timesteps", float("inf"), r"hyperparameter n_timesteps must be an integer >= 1, got inf"),
    ("ppo", "gamma", 1.5, r"hyperparameter gamma must be a finite number in \(0\.0, 1\.0\], got 1\.5"),
    ("ppo", "gamma", 0.0, r"hyperparameter gamma must be a finite number in \(0\.0, 1\.0\], got 0\.0"),
    ("ppo", "gamma", float("nan"), r"hyperparameter gamma must be a finite number in \(0\.0, 1\.0\], got nan"),
    ("ppo", "learning_rate", float("nan"), r"hyperparameter learning_rate must be a finite number > 0\.0, got nan"),
    ("ppo", "learning_rate", -3e-4, r"hyperparameter learning_rate must be a finite number > 0\.0, got -0\.0003"),
    ("ppo", "learning_rate", "fast", r"hyperparameter learning_rate must be a finite number > 0\.0, got 'fast'"),
    ("ppo", "learning_rate", "lin_abc", r"learning_rate \(lin_<start>\) start must be a finite number > 0\.0"),
    ("ppo", "learning_rate", "lin_-1", r"learning_rate \(lin_<start>\) start must be a finite number > 0\.0"),
    ("ppo", "batch_size", 0, r"hyperparameter batch_size must be an integer >= 1, got 0"),
    ("ppo", "n_steps", 31.5, r"hyperparameter n_steps must be an integer >= 1, got 31\.5"),
    ("ppo", "gae_lambda", 1.5, r"hyperparameter gae_lambda must be a finite number in \[0\.0, 1\.0\], got 1\.5"),
    ("ppo", "clip_range", 0, r"hyperparameter clip_range must be a finite number > 0\.0, got 0"),
    ("sac", "buffer_size", 0, r"hyperparameter buffer_size must be an integer >= 1, got 0"),
    ("sac", "tau", 2.0, r"hyperparameter tau must be a finite number in \(0\.0, 1\.0\], got 2\.0"),
    ("td3", "noise_std", "abc", r"hyperparameter noise_std must be a finite number >= 0\.0, got 'abc'"),
    ("td3", "noise_type", "gaussian", r"hyperparameter noise_type must be one of \['normal', 'ornstein-uhlenbeck'\]"),
    ("ppo", "env_kwargs", "[1, 2]", r"hyperparameter env_kwargs must be a mapping of env arguments, got \[1, 2\]"),
    # train_freq 0 failed late (an AssertionError in SB3's collect_rollouts); 0 gradient steps trained nothing
    ("sac", "train_freq", 0, r"hyperparameter train_freq must be an integer >= 1, got 0"),
    ("sac", "train_freq", 2.5, r"hyperparameter train_freq must be an integer >= 1, got 2\.5"),
    ("sac", "train_freq", [0, "step"], r"hyperparameter train_freq\[0\] must be an integer >= 1, got 0"),
    ("sac", "train_freq", [1, "epoch"], r"hyperparameter train_freq\[1\] must be one of \['episode', 'step'\]"),
    ("sac", "train_freq", [1, "step", 2], r"hyperparameter train_freq must be an integer >= 1 or \[integer >= 1"),
    ("sac", "gradient_steps", 0, r"hyperparameter gradient_steps must be -1 \(one per env step collected\) or an "
                                 r"integer >= 1, got 0"),
    ("sac", "gradient_steps", -2, r"hyperparameter gradient_steps must be -1 .* or an integer >= 1, got -2"),
    ("td3", "gradient_steps", "many", r"hyperparameter gradient_steps must be -1 .* got 'many'"),
    ("ppo", "ent_coef", -0.01, r"hyperparameter ent_coef must be a finite number >= 0\.0, got -0\.01"),
    ("ppo", "ent_coef", float("nan"), r"hyperparameter ent_coef must be a finite number >= 0\.0, got nan"),
    ("sac", "ent_coef", "auto_-1", r"hyperparameter ent_coef \(auto_<init>\) init must be a finite number > 0\.0"),
    ("sac", "ent_coef", "automatic", r"hyperparameter ent_coef must be a finite number >= 0\.0, 'auto' or "
                                     r"'auto_<init>', got 'automatic'"),
])
def test_a_bad_hyperparameter_value_is_refused_by_key_and_range_before_a_run_folder(algo, key, value, match, tmp_path):
    short = {} if key == "n_timesteps" else {"timesteps": 64}  # the old code trained on: keep it short
    with pytest.raises(ValueError, match=match):
        training.train(SPEED, algo, hyperparams={**TINY_PPO, key: value} if algo == "ppo" else {key: value},
                       progress_bar=False, eval_freq=0, run_dir=tmp_path / "r", **short)
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("algo, key, match", [
    ("ppo", "bogus_key", r"unknown hyperparameter 'bogus_key' \(neither an argument of PPO nor a key train\.py "
                         r"reads itself\); valid: batch_size, clip_range"),
    ("ppo", "bach_size", r"unknown hyperparameter 'bach_size' .*; nearest: batch_size"),
    ("ppo", "learning_rat", r"unknown hyperparameter 'learning_rat' .*; nearest: learning_rate"),
    ("sac", "clip_range", r"unknown hyperparameter 'clip_range' \(neither an argument of SAC"),  # PPO's only
    ("ppo", "seed", r"hyperparameter 'seed' is set by train\.py itself \(--seed\)"),
    ("ppo", "verbose", r"hyperparameter 'verbose' is set by train\.py itself \(--verbose\)"),
])
def test_an_unknown_hyperparameter_is_refused_with_the_nearest_valid_keys_before_a_run_folder(algo, key, match,
                                                                                             tmp_path):
    with pytest.raises(ValueError, match=match):  # PPO.__init__'s TypeError after config.yml was written before
        training.train(SPEED, algo, timesteps=64, hyperparams={key: 1}, progress_bar=False, eval_freq=0,
                       run_dir=tmp_path / "r")
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("algo", config.ALGOS)
def test_every_committed_hyperparameter_entry_passes_the_checks(algo):
    table = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
    for env_id, hp in table.items():
        checked = config.check_hyperparams(dict(hp), algo, env_id)
        assert isinstance(checked["n_timesteps"], int) and checked["n_timesteps"] == int(float(hp["n_timesteps"]))


@pytest.mark.parametrize("key, value, expected", [
    ("n_timesteps", "1e6", 1_000_000),  # PyYAML's reading of n_timesteps=1e6
    ("n_timesteps", 2.0e5, 200_000),  # rl-zoo3's !!float 2e5
    ("n_envs", np.int64(4), 4),
    ("n_steps", 256.0, 256),  # Ray Tune's quniform
    ("learning_rate", "lin_3e-4", "lin_3e-4"),  # rl-zoo3's linear schedule, kept for split_hyperparams
    ("learning_rate", "3e-4", "3e-4"),
    ("learning_rate", 1e-3, 1e-3),
    ("gamma", 1.0, 1.0),
    ("gamma", "9.9e-1", 0.99),
    ("gae_lambda", 0.0, 0.0),
])
def test_valid_hyperparameter_forms_are_kept(key, value, expected):
    checked = config.check_hyperparams({key: value}, "ppo", SPEED)
    assert checked[key] == expected and type(checked[key]) is type(expected)


# ---------------------------------------------------------------------------------------- train.py usage errors
def _usage_error(main, argv, capsys) -> str:
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and "usage:" in err and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("argv, message", [
    (["--env", "Nope-v0"], "argument --env: unknown env id 'Nope-v0'; trailer_gym ids nearest: "),
    (["--hyperparams", "foo"], "argument --hyperparams/--params: --hyperparams expects KEY=VALUE (e.g. gamma=0.99), "
                               "got 'foo'"),
    (["--hyperparams", "=1"], "expects KEY=VALUE (e.g. gamma=0.99), got '=1'"),
    (["--hyperparams", "x={a: ["], "argument --hyperparams/--params: --hyperparams 'x={a: [': the value is not YAML"),
    (["--conf-file", "/nonexistent.yml"], "argument -conf/--conf-file: hyperparameter file '/nonexistent.yml': "
                                          "cannot read it (No such file or directory)"),
    (["--hyperparams", "n_timesteps=abc"], "hyperparameter n_timesteps must be an integer >= 1, got 'abc'"),
    (["--hyperparams", "n_envs=abc"], "hyperparameter n_envs must be an integer >= 1, got 'abc'"),
    (["--hyperparams", "n_envs=2.7"], "hyperparameter n_envs must be an integer >= 1, got 2.7"),
    (["--hyperparams", "gamma=1.5"], "hyperparameter gamma must be a finite number in (0.0, 1.0], got 1.5"),
    (["--hyperparams", "learning_rate=.nan"], "hyperparameter learning_rate must be a finite number > 0.0, got nan"),
    (["--hyperparams", "bogus_key=1"], "unknown hyperparameter 'bogus_key'"),
])
def test_train_cli_bad_input_is_a_usage_error_before_a_run_folder(argv, message, capsys, tmp_path):
    short = [] if any(a.startswith("n_timesteps=") for a in argv) else ["--timesteps", "64"]  # old code trained on
    err = _usage_error(training.main, ["--run-dir", str(tmp_path / "r"), "--no-progress-bar", "--eval-freq", "0",
                                       *short, *argv], capsys)
    assert message in err, err
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("text, message", [
    ("- [1, 2]\n", "must map env ids to mappings of hyperparameters"),
    ("a: [\n", "not YAML"),
    ("trailer_gym/SuitcaseSpeed-v0: {n_envs: 2}\n", "has no entry for trailer_gym/TrailerSpeed-v0"),
])
def test_train_cli_refuses_a_bad_conf_file_by_name(text, message, capsys, tmp_path):
    conf = tmp_path / "hp.yml"
    conf.write_text(text)
    err = _usage_error(training.main, ["--run-dir", str(tmp_path / "r"), "--conf-file", str(conf)], capsys)
    assert str(conf) in err and message in err, err
    assert not (tmp_path / "r").exists()


# ---------------------------------------------------------------------------------------- evaluate.py usage errors
@pytest.mark.parametrize("argv, message", [
    (["--env", "Nope-v0"], "argument --env: unknown env id 'Nope-v0'"),
    (["--env-kwargs", "[1, 2]"], "argument --env-kwargs: must be a YAML mapping of env arguments"),
    (["--env-kwargs", "{a: ["], "argument --env-kwargs: not YAML"),
    (["--env", "TrailerHitchDamper-v0", "--env-kwargs", "{c1_max: .nan}", "--model", "none"],
     "--env-kwargs {'c1_max': nan}: c1_max must be a number (not NaN), got nan"),
    (["--env-kwargs", "{bogus: 1}", "--model", "none"], "--env-kwargs {'bogus': 1}: "),
])
def test_evaluate_cli_bad_input_is_a_usage_error_before_the_out_folder(argv, message, capsys, tmp_path):
    err = _usage_error(evaluation.main, ["--out", str(tmp_path / "out"), "--episodes", "1", "--no-plots", *argv],
                       capsys)
    assert message in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("env, spec, message", [
    ("TrailerSpeed-v0", "constant:5000", "--model 'constant:5000': constant:<c1> sets the hitch damper's c1"),
    ("TrailerHitchDamper-v0", "constant:-5", "--model 'constant:-5': constant:<c1>: c1 must be a finite number in "
                                             "[0.0, 20000.0] N s/m (the env's c1_min, c1_max), got -5.0"),
    ("TrailerHitchDamper-v0", "constant:abc", "--model 'constant:abc': constant:<c1>: c1 must be a finite number in "
                                              "[0.0, 20000.0] N s/m (the env's c1_min, c1_max), got 'abc'"),
    ("TrailerHitchDamper-v0", "low=constant:1e12", "--model 'low=constant:1e12': constant:<c1>: c1 must be"),
])
def test_evaluate_cli_refuses_a_constant_damper_by_model_and_range_before_the_out_folder(env, spec, message, capsys,
                                                                                        tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        evaluation.main(["--env", env, "--model", "none", spec, "--out", str(tmp_path / "out"), "--episodes", "1",
                         "--no-plots"])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and message in err and "Traceback" not in err, err
    assert not (tmp_path / "out").exists()


def test_the_checked_entry_points_still_accept_a_good_run(tmp_path):
    """The same checks pass a tiny valid PPO run and a constant damper evaluation (the paths they guard)."""
    run = training.train(DAMPER, "ppo", timesteps=64, n_envs=2, hyperparams={**TINY_PPO, "learning_rate": "lin_3e-4",
                                                                            "n_timesteps": "1e6"},
                         progress_bar=False, eval_freq=0, run_dir=tmp_path / "r")
    saved = yaml.safe_load((Path(run) / "config.yml").read_text())
    assert saved["n_timesteps"] == 64 and saved["hyperparams"]["learning_rate"] == "lin_3e-4"
    text = evaluation.evaluate(DAMPER, ["constant:5000"], episodes=1, out=tmp_path / "out", plots=False, quiet=True)
    assert "constant:5000" in text


@pytest.mark.parametrize("algo, given, used", [
    ("sac", {"train_freq": [4, "episode"]}, {"train_freq": (4, "episode")}),  # rl-zoo3's YAML list: SB3's tuple
    ("sac", {"train_freq": "8", "gradient_steps": -1}, {"train_freq": 8, "gradient_steps": -1}),
    ("sac", {"ent_coef": "auto_0.01"}, {"ent_coef": "auto_0.01"}),
    ("td3", {"gradient_steps": 8.0}, {"gradient_steps": 8}),
    ("ppo", {"ent_coef": 0.0}, {"ent_coef": 0.0}),
])
def test_good_train_freq_gradient_steps_and_ent_coef_values_pass_in_the_form_sb3_takes(algo, given, used):
    assert config.check_hyperparams(given, algo, "test") == used
