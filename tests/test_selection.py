"""The committed agent is chosen on the validation block (evaluations.npz), never on the test block."""

import numpy as np
import pytest

from trailer_gym.rl import selection


def _run(folder, results):
    folder.mkdir()
    np.savez(folder / "evaluations.npz", timesteps=np.arange(len(results)), results=np.array(results))
    (folder / "best_model.zip").write_bytes(folder.name.encode())
    return folder


def test_the_run_with_the_best_validation_evaluation_is_committed(tmp_path):
    runs = [_run(tmp_path / "s0", [[1.0, 3.0], [5.0, 5.0]]),  # best evaluation 5
            _run(tmp_path / "s1", [[9.0, 7.0], [0.0, 0.0]]),  # best evaluation 8 (an earlier one)
            _run(tmp_path / "s2", [[6.0, 6.0]])]
    best = selection.commit(runs, tmp_path / "trained")
    assert best.name == "s1"
    assert (tmp_path / "trained" / "best_model.zip").read_bytes() == b"s1"
    table = (tmp_path / "trained" / "selection.md").read_text()
    assert "| s0 | 5 |" in table and "| s1 | 8 | chosen" in table and "| s2 | 6 |" in table


def test_a_new_agent_leaves_no_file_of_the_previous_one(tmp_path):
    into = tmp_path / "trained"
    normalized = _run(tmp_path / "old", [[1.0]])
    (normalized / "best_vecnormalize.pkl").write_bytes(b"old statistics")
    selection.commit([normalized], into)
    assert (into / "best_vecnormalize.pkl").exists()
    selection.commit([_run(tmp_path / "new", [[2.0]])], into)  # trained without VecNormalize
    assert (into / "best_model.zip").read_bytes() == b"new" and not (into / "best_vecnormalize.pkl").exists()


def test_an_unfinished_run_is_refused_by_name(tmp_path):
    (tmp_path / "s0").mkdir()
    with pytest.raises(FileNotFoundError, match="s0"):
        selection.choose([tmp_path / "s0"])
