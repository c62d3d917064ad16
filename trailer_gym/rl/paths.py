"""Where the training side finds the agents' artefacts: ``agents/`` (hyperparameters, trained agents,
results) and ``runs/`` beside ``trailer_gym/`` in a checkout, else in the working directory."""

from __future__ import annotations

from pathlib import Path


def repo_root() -> Path:
    """The checkout holding ``agents/hyperparams`` beside ``trailer_gym/`` (else the working directory)."""
    root = Path(__file__).resolve().parents[2]
    return root if (root / "agents" / "hyperparams").is_dir() else Path.cwd()


AGENTS_DIR = repo_root() / "agents"
HYPERPARAMS_DIR = AGENTS_DIR / "hyperparams"
RUNS_DIR = repo_root() / "runs"
