"""The committed agent is chosen on the validation block (evaluations.npz), never on the test block:
first the configuration by the IQM of its seeds' scores, then its best seed."""

import numpy as np
import pytest
import yaml

from trailer_gym.rl import selection


def _run(folder, results, seed=0, algo="sac", **hyperparams):
    folder.mkdir(parents=True)
    np.savez(folder / "evaluations.npz", timesteps=np.arange(len(results)), results=np.array(results))
    (folder / "best_model.zip").write_bytes(folder.name.encode())
    config = {"env_id": "trailer_gym/TrailerSpeed-v0", "algo": algo, "seed": seed, "n_timesteps": 1000,
              "checkpoint_freq": 10 * seed, "hyperparams": hyperparams}  # checkpointing makes no configuration
    (folder / "config.yml").write_text(yaml.safe_dump(config))
    return folder


def _sweep(root, scores, **kw):
    return [_run(root / f"s{seed}", [[score]], seed=seed, **kw) for seed, score in enumerate(scores)]


def test_the_best_configuration_by_iqm_not_the_best_single_run_is_committed(tmp_path):
    # IQM of 4 scores (trim one each side): steady 5.0, scattered 3.0, though scattered has the best run
    steady = _sweep(tmp_path / "steady", [4.0, 5.0, 5.0, 6.0], algo="tqc")
    scattered = _sweep(tmp_path / "scattered", [0.0, 1.0, 5.0, 9.0], algo="sac")
    best = selection.commit(steady + scattered, tmp_path / "trained", min_seeds=4)
    assert best == tmp_path / "steady" / "s3"
    assert (tmp_path / "trained" / "best_model.zip").read_bytes() == b"s3"
    table = (tmp_path / "trained" / "selection.md").read_text()
    assert "| 4 | 5 |" in table and "| 4 | 3 |" in table  # each configuration's IQM
    assert "| s3 | tqc-" in table and "| 6 | chosen" in table and "| 9 |\n" in table


def test_within_a_configuration_the_run_with_the_best_evaluation_is_committed(tmp_path):
    runs = [_run(tmp_path / "s0", [[1.0, 3.0], [5.0, 5.0]], seed=0),  # best evaluation 5
            _run(tmp_path / "s1", [[9.0, 7.0], [0.0, 0.0]], seed=1),  # best evaluation 8 (an earlier one)
            _run(tmp_path / "s2", [[6.0, 6.0]], seed=2)]
    assert selection.commit(runs, tmp_path / "trained", min_seeds=3).name == "s1"


def test_hyperparams_make_another_configuration_and_seeds_do_not(tmp_path):
    a = _run(tmp_path / "a", [[1.0]], seed=0, residual="sway_control")
    b = _run(tmp_path / "b", [[1.0]], seed=1, residual="sway_control")
    c = _run(tmp_path / "c", [[1.0]], seed=0, residual="sway_control", residual_shield=True)
    assert [len(m) for m in selection.choose([a, b, c], min_seeds=1).configurations.values()] == [2, 1]


def test_a_configuration_with_too_few_seeds_is_not_a_candidate(tmp_path):
    few = _sweep(tmp_path / "few", [100.0, 100.0], algo="ppo")
    enough = _sweep(tmp_path / "enough", [1.0, 2.0, 3.0], algo="sac")
    chosen = selection.choose(few + enough, min_seeds=3)
    assert chosen.best == tmp_path / "enough" / "s2"
    with pytest.raises(ValueError, match="min_seeds=3 seeds .the most is 2"):
        selection.choose(few, min_seeds=3)


@pytest.mark.parametrize("min_seeds", [0, -1])
def test_min_seeds_below_one_is_refused_by_name(tmp_path, min_seeds):
    with pytest.raises(ValueError, match="min_seeds: need >= 1"):
        selection.choose([_run(tmp_path / "s0", [[1.0]])], min_seeds=min_seeds)


def test_the_same_seed_twice_in_a_configuration_is_refused(tmp_path):
    runs = [_run(tmp_path / "first", [[1.0]], seed=3), _run(tmp_path / "again", [[2.0]], seed=3)]
    with pytest.raises(ValueError, match="first and .*again are the same configuration and seed 3"):
        selection.choose(runs, min_seeds=1)


def test_a_new_agent_leaves_no_file_of_the_previous_one(tmp_path):
    into = tmp_path / "trained"
    normalized = _run(tmp_path / "old", [[1.0]])
    (normalized / "best_vecnormalize.pkl").write_bytes(b"old statistics")
    selection.commit([normalized], into, min_seeds=1)
    assert (into / "best_vecnormalize.pkl").exists()
    selection.commit([_run(tmp_path / "new", [[2.0]])], into, min_seeds=1)  # trained without VecNormalize
    assert (into / "best_model.zip").read_bytes() == b"new" and not (into / "best_vecnormalize.pkl").exists()


@pytest.mark.parametrize("missing", ["evaluations.npz", "config.yml"])
def test_an_unfinished_run_is_refused_by_name(tmp_path, missing):
    run = _run(tmp_path / "s0", [[1.0]])
    (run / missing).unlink()
    with pytest.raises(FileNotFoundError, match=f"s0/{missing}"):
        selection.choose([run], min_seeds=1)


def test_the_default_candidate_needs_the_protocols_ten_seeds(tmp_path):
    assert selection.MIN_SEEDS == 10
    with pytest.raises(ValueError, match="min_seeds=10"):
        selection.main([str(r) for r in _sweep(tmp_path, [1.0] * 9)] + ["--into", str(tmp_path / "x")])


def _summary(results, run, label="res"):
    """What ``report --collect`` writes beside a run's test rows: its config.yml, its validation score."""
    config = yaml.safe_load((run / "config.yml").read_text())
    path = results / label / f"{config['seed']}.config.yml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump({"controller": label, "validation_score": selection.validation_score(run),
                                    "trained_config": config}))
    return path


def test_a_run_not_kept_enters_by_its_summary_in_its_own_configuration(tmp_path):
    kept = _sweep(tmp_path / "kept", [1.0, 7.0, 3.0], algo="tqc")
    gone = [_summary(tmp_path / "results", run) for run in _sweep(tmp_path / "gone", [0, 0, 0, 2.0, 4.0],
                                                                     algo="tqc")[3:]]  # seeds 3 and 4
    other = _sweep(tmp_path / "other", [2.0] * 5, algo="sac")
    best = selection.commit(kept + gone + other, tmp_path / "trained", min_seeds=5)
    assert best == kept[1]  # tqc's IQM over all five seeds is 3 (2, 3, 4), above sac's 2
    table = (tmp_path / "trained" / "selection.md").read_text()
    assert "| res/3 (summary) | tqc-" in table and "| res/4 (summary) | tqc-" in table and "| 5 | 3 |" in table


def test_a_chosen_run_not_kept_is_refused_naming_the_seed_to_train_again(tmp_path):
    kept = _sweep(tmp_path / "kept", [1.0, 2.0])
    gone = _summary(tmp_path / "results", _sweep(tmp_path / "gone", [0, 0, 9.0])[2])
    with pytest.raises(ValueError, match="res/2.config.yml, a summary .* train seed 2 again"):
        selection.commit(kept + [gone], tmp_path / "trained", min_seeds=3)
    assert not (tmp_path / "trained").exists()


@pytest.mark.parametrize("missing", ["validation_score", "trained_config"])
def test_a_summary_without_what_selection_needs_is_refused_by_name(tmp_path, missing):
    path = _summary(tmp_path / "results", _run(tmp_path / "s0", [[1.0]]))
    written = yaml.safe_load(path.read_text())
    del written[missing]
    path.write_text(yaml.safe_dump(written))
    with pytest.raises(ValueError, match=f"0.config.yml: this run summary records no {missing}"):
        selection.choose([path], min_seeds=1)
