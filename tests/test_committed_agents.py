"""Every committed agent (agents/trained/<id>) is one of the reported runs, and reproduces its test rows.

The committed model, statistics and config.yml are a copy of one run's; that run's summary under
agents/results/ holds its returns on the test block. Replaying the first test episodes with the
committed files must give those returns, so the README's tables describe the agent a user loads.
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

from trailer_gym.rl.evaluation import rollout
from trailer_gym.rl.report import load_run
from trailer_gym.rl.protocol import TEST_SEEDS

ROOT = Path(__file__).resolve().parents[1]
TRAINED = ROOT / "agents" / "trained"
RESULTS = ROOT / "agents" / "results"
IDS = sorted(p.name for p in TRAINED.iterdir() if (p / "config.yml").is_file())
EPISODES = 4


def _reported_runs(env_id: str) -> list[dict]:
    """The reported runs trained with the committed config.yml (the same seed and settings)."""
    config = yaml.safe_load((TRAINED / env_id / "config.yml").read_text())
    return [load_run(csv) for csv in sorted((RESULTS / env_id).glob(f"*/{config['seed']}.csv"))
            if yaml.safe_load(csv.with_suffix(".config.yml").read_text()).get("trained_config") == config]


def test_every_id_has_a_committed_agent():
    assert IDS == sorted(p.name for p in RESULTS.iterdir() if p.is_dir())


@pytest.mark.slow
@pytest.mark.parametrize("env_id", IDS)
def test_the_committed_agent_reproduces_its_reported_test_returns(env_id):
    # a run's policy behind a wrapper added after training (the _posthoc rows) shares its config.yml,
    # so the test asks for exactly one candidate whose returns the committed files reproduce
    candidates = _reported_runs(env_id)
    assert candidates, f"{env_id}: no reported run was trained with the committed config.yml"
    seeds = list(TEST_SEEDS[:EPISODES])
    replay, _ = rollout(f"trailer_gym/{env_id}", f"committed={TRAINED / env_id}", seeds)
    same = [run["path"] for run in candidates if list(run["seeds"][:EPISODES]) == seeds
            and np.allclose(replay.returns, run["return"][:EPISODES], rtol=1e-6, atol=0)
            and np.array_equal(replay.failed, run["failed"][:EPISODES])]
    assert len(same) == 1, (f"{env_id}: replayed returns {replay.returns} match {same} of "
                            f"{[str(run['path']) for run in candidates]}")
