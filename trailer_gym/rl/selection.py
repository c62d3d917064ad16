"""Choose the committed agent of multi-seed trainings on the validation block, and commit it.

    python -m trailer_gym.rl.selection --into agents/trained/TrailerSpeed-v0 runs/sweeps/NAME/runs/*

Each run's ``best_model.zip`` is the model of its best evaluation on the fixed validation episodes
(the EvalCallback's seeds, ``protocol.VALIDATION_SEEDS``); its score is that evaluation's mean
return, read from ``evaluations.npz``. The rule has two stages:

1. The runs are grouped by configuration: what their config.yml says they were trained and
   validated with, less the seed (``CONFIGURATION_KEYS``). A configuration with at least
   ``min_seeds`` seeds (the protocol's ten, ``RUN_SEEDS``: the committed algorithm's headline runs)
   is a candidate; the candidate with the highest IQM of its runs' scores is chosen.
2. Within it, the run with the highest score is committed.

Why not the single best run over all configurations: the maximum over seeds rewards a
configuration's spread as much as its level, so it favours the configuration whose seeds scatter
most, and its margin is often below what the validation block resolves (Henderson et al. 2018,
"Deep Reinforcement Learning that Matters", AAAI, doi:10.1609/aaai.v32i1.11694; Agarwal et al.
2021, "Deep RL at the Edge of the Statistical Precipice", NeurIPS, arXiv:2108.13264, whose IQM is
the aggregate here as in the report).

A run whose folder was not kept enters by its committed summary instead
(``agents/results/<id>/<label>/<seed>.config.yml``, which ``python -m trailer_gym.rl.report --collect``
writes with the run's ``validation_score`` and ``trained_config``), so that ranking ten seeds never
means training them again; only the chosen run needs its folder.

The chosen run is copied (model, VecNormalize statistics, config.yml, command.txt; those the run
lacks are removed from the target, so nothing of a previous agent stays) with a ``selection.md``
listing every configuration and run with its score. The test block plays no part in the choice.
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
from collections import defaultdict
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml
from scipy.stats import trim_mean

from trailer_gym.rl.protocol import RUN_SEEDS

ARTEFACTS = ("best_model.zip", "best_vecnormalize.pkl", "config.yml", "command.txt")
# config.yml fields that shape a run's training and validation score; the seed, resuming,
# checkpointing and the library versions do not make another configuration
CONFIGURATION_KEYS = ("env_id", "algo", "n_timesteps", "n_envs", "eval_freq", "eval_episodes", "eval_seed",
                      "hyperparams")
MIN_SEEDS = len(RUN_SEEDS)


class Selection(NamedTuple):
    best: Path  # the committed run
    scores: dict[Path, float]  # every run's validation score
    configurations: dict[str, list[Path]]  # configuration name -> its runs
    chosen: str  # the chosen configuration's name


SUMMARY_SUFFIX = ".config.yml"  # a run summary of agents/results, standing in for a run folder not kept


def is_summary(run: str | Path) -> bool:
    return Path(run).name.endswith(SUMMARY_SUFFIX)


def _summary(path: Path) -> dict:
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such run summary")
    return yaml.safe_load(path.read_text()) or {}


def validation_score(run: str | Path) -> float:
    """Mean return of the run's best evaluation on the validation episodes (``evaluations.npz``), or
    the ``validation_score`` a run summary recorded from it."""
    run = Path(run)
    if is_summary(run):
        score = _summary(run).get("validation_score")
        if score is None:
            raise ValueError(f"{run}: this run summary records no validation_score; pass the run folder")
        return float(score)
    path = run / "evaluations.npz"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: not a finished training run (no evaluations.npz)")
    return float(np.load(path)["results"].mean(axis=1).max())


def _config(run: Path) -> dict:
    if is_summary(run):
        config = _summary(run).get("trained_config")
        if not config:
            raise ValueError(f"{run}: this run summary records no trained_config; pass the run folder")
        return config
    path = run / "config.yml"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: a training run's config.yml is needed to tell its configuration")
    return yaml.safe_load(path.read_text())


def run_name(run: Path) -> str:
    """A run folder's name, or a summary's ``<label>/<seed> (summary)``."""
    return f"{run.parent.name}/{run.name.removesuffix(SUMMARY_SUFFIX)} (summary)" if is_summary(run) else run.name


def configuration(config: dict) -> str:
    """A configuration's name: its algorithm and a digest of ``CONFIGURATION_KEYS`` (seed left out)."""
    fields = yaml.safe_dump({key: config.get(key) for key in CONFIGURATION_KEYS}, sort_keys=True)
    return f"{config.get('algo')}-{hashlib.sha1(fields.encode()).hexdigest()[:8]}"


def iqm(scores) -> float:
    """The interquartile mean, the report's aggregate (rliable's ``aggregate_iqm`` is this 25 % trimmed
    mean; scipy's, so that selection needs only the training extra)."""
    return float(trim_mean(np.asarray(scores, dtype=float), proportiontocut=0.25, axis=None))


def choose(runs, min_seeds: int = MIN_SEEDS) -> Selection:
    """The configuration with the best IQM validation score among those with ``min_seeds`` seeds,
    and its best run."""
    runs = [Path(run) for run in runs]
    if not runs:
        raise ValueError("runs: need at least one training run folder")
    if min_seeds < 1:
        raise ValueError(f"min_seeds: need >= 1, got {min_seeds}")
    scores = {run: validation_score(run) for run in runs}
    groups: dict[str, dict[int, Path]] = defaultdict(dict)
    for run in runs:
        config = _config(run)
        seeds = groups[configuration(config)]
        seed = config.get("seed")
        if seed in seeds:
            raise ValueError(f"runs: {seeds[seed]} and {run} are the same configuration and seed {seed}; pass one")
        seeds[seed] = run
    configurations = {name: sorted(seeds.values()) for name, seeds in groups.items()}
    candidates = {name: members for name, members in configurations.items() if len(members) >= min_seeds}
    if not candidates:
        most = max(len(members) for members in configurations.values())
        raise ValueError(f"runs: no configuration has min_seeds={min_seeds} seeds (the most is {most})")
    chosen = max(candidates, key=lambda name: iqm([scores[run] for run in candidates[name]]))
    return Selection(max(candidates[chosen], key=scores.get), scores, configurations, chosen)


def _differences(configurations: dict[str, list[Path]]) -> dict[str, str]:
    """Per configuration, the fields (hyperparams spread out) in which the configurations differ."""
    fields = {}
    for name, members in configurations.items():
        config = _config(members[0])
        flat = {key: config.get(key) for key in CONFIGURATION_KEYS if key != "hyperparams"}
        fields[name] = flat | dict(config.get("hyperparams") or {})
    keys = sorted({key for flat in fields.values() for key in flat})
    varying = [key for key in keys if len({repr(flat.get(key)) for flat in fields.values()}) > 1]
    return {name: ", ".join(f"{key}={flat.get(key)}" for key in varying) or "-" for name, flat in fields.items()}


def _table(selection: Selection, min_seeds: int) -> str:
    lines = ["| configuration | seeds | IQM validation return | differs in |", "|---|---|---|---|"]
    differences = _differences(selection.configurations)
    for name, members in selection.configurations.items():
        note = " chosen" if name == selection.chosen else ("" if len(members) >= min_seeds else " too few seeds")
        lines.append(f"| {name} | {len(members)} | {iqm([selection.scores[r] for r in members]):.6g} | "
                     f"{differences[name]} |{note}")
    lines += ["", "| run | configuration | validation return |", "|---|---|---|"]
    for name, members in selection.configurations.items():
        lines += [f"| {run_name(run)} | {name} | {selection.scores[run]:.6g} |"
                  + (" chosen" if run == selection.best else "") for run in members]
    return "\n".join(lines)


def commit(runs, into: str | Path, min_seeds: int = MIN_SEEDS) -> Path:
    """Copy the chosen run's artefacts to ``into`` and write selection.md; returns the chosen run."""
    selection = choose(runs, min_seeds)
    best, into = selection.best, Path(into)
    if is_summary(best):
        raise ValueError(f"runs: the chosen run is {best}, a summary whose run folder was not kept; its model is "
                         f"needed: train seed {_config(best).get('seed')} again (seeded training is deterministic) "
                         "and pass its folder instead")
    into.mkdir(parents=True, exist_ok=True)
    for name in ARTEFACTS:
        if (best / name).is_file():
            shutil.copy2(best / name, into / name)
        else:  # a previous agent's file (e.g. its VecNormalize statistics) must not outlive it
            (into / name).unlink(missing_ok=True)
    (into / "selection.md").write_text(
        "# Selection on the validation block\n\n"
        "Score: the mean return of each run's best evaluation on the fixed validation episodes (evaluations.npz).\n"
        f"Rule: among the configurations with at least {min_seeds} seeds, the one with the highest IQM score;\n"
        f"within it, the best run. The committed model is {best.name}'s best_model.zip.\n"
        "A run marked (summary) enters by the validation score its committed run summary records.\n\n"
        f"{_table(selection, min_seeds)}\n")
    return best


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(prog="python -m trailer_gym.rl.selection", description=__doc__.splitlines()[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("runs", nargs="+", help="training run folders (each with evaluations.npz, best_model.zip, "
                                                "config.yml), of one or more configurations, or the run summaries "
                                                "(agents/results/ID/LABEL/SEED.config.yml) of runs not kept")
    parser.add_argument("--into", required=True, help="where the chosen agent goes, e.g. agents/trained/ID")
    parser.add_argument("--min-seeds", type=int, default=MIN_SEEDS,
                        help="seeds a configuration needs to be a candidate (the protocol's headline runs)")
    args = parser.parse_args(argv)
    best = commit(args.runs, args.into, args.min_seeds)
    print(f"chosen on validation: {best} -> {args.into}")
    return best


if __name__ == "__main__":
    main()
