"""Choose the committed agent of a multi-seed training on the validation block, and commit it.

    python -m trailer_gym.rl.selection --into agents/trained/TrailerSpeed-v0 runs/sweeps/NAME/runs/ppo_*

Each run's ``best_model.zip`` is the model of its best evaluation on the fixed validation episodes
(the EvalCallback's seeds, ``protocol.VALIDATION_SEEDS``); its score is that evaluation's mean
return, read from ``evaluations.npz``. The run with the highest score is copied (model,
VecNormalize statistics, config.yml, command.txt; those the run lacks are removed from the target,
so nothing of a previous agent stays) with a ``selection.md`` listing every run's score. The test
block plays no part in the choice.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np

ARTEFACTS = ("best_model.zip", "best_vecnormalize.pkl", "config.yml", "command.txt")


def validation_score(run: str | Path) -> float:
    """Mean return of the run's best evaluation on the validation episodes (``evaluations.npz``)."""
    path = Path(run) / "evaluations.npz"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not a finished training run (no evaluations.npz)")
    return float(np.load(path)["results"].mean(axis=1).max())


def choose(runs) -> tuple[Path, dict[Path, float]]:
    """(the run with the best validation score, every run's score)."""
    scores = {Path(run): validation_score(run) for run in runs}
    if not scores:
        raise ValueError("runs: need at least one training run folder")
    return max(scores, key=scores.get), scores


def commit(runs, into: str | Path) -> Path:
    """Copy the chosen run's artefacts to ``into`` and write selection.md; returns the chosen run."""
    best, scores = choose(runs)
    into = Path(into)
    into.mkdir(parents=True, exist_ok=True)
    for name in ARTEFACTS:
        if (best / name).is_file():
            shutil.copy2(best / name, into / name)
        else:  # a previous agent's file (e.g. its VecNormalize statistics) must not outlive it
            (into / name).unlink(missing_ok=True)
    rows = "\n".join(f"| {run.name} | {score:.4g} |{' chosen' if run == best else ''}"
                     for run, score in sorted(scores.items(), key=lambda kv: kv[0].name))
    (into / "selection.md").write_text(
        "# Selection on the validation block\n\n"
        "Mean return of each run's best evaluation on the fixed validation episodes (evaluations.npz);\n"
        f"the committed model is {best.name}'s best_model.zip.\n\n| run | validation return |\n|---|---|\n{rows}\n")
    return best


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(prog="python -m trailer_gym.rl.selection", description=__doc__.splitlines()[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("runs", nargs="+", help="training run folders (each with evaluations.npz, best_model.zip)")
    parser.add_argument("--into", required=True, help="where the chosen agent goes, e.g. agents/trained/ID")
    args = parser.parse_args(argv)
    best = commit(args.runs, args.into)
    print(f"chosen on validation: {best} -> {args.into}")
    return best


if __name__ == "__main__":
    main()
