"""Benchmark report from committed per-run summaries (``python -m trailer_gym.rl.report``; needs rliable).

Summaries (agents/results/README.md): ``<results>/<env>/<controller>/<run seed>.csv``, one row per
held-out test episode (``protocol.TEST_SEEDS``) with ``seed, return, failed, cause`` and the
metrics of ``trailer_gym.rl.metrics.episode_metrics``, beside ``<run seed>.config.yml`` (env id, env
kwargs, controller spec, kind, what it knows, the episode seeds). ``--collect`` writes them:

    python -m trailer_gym.rl.report --collect --env TrailerSpeed-v0 --model none brake sway_control
    python -m trailer_gym.rl.report --collect --env TrailerSpeed-v0 --model ppo=runs/RUN --run-seed 3
    python -m trailer_gym.rl.report [--results agents/results] [--out docs/results] [--readme README.md] [--workers 2]

The report, per env: IQM of the return with its 95 % stratified-bootstrap interval
(``rliable.library.get_interval_estimates``), the failure rate over all run x episode pairs with
its Wilson interval, and the probability of improvement of each agent over each non-oracle
baseline that observes no more than it (``observes_at_least``: a baseline collected with env kwargs
such as ``observe_distance`` faces only agents tested with them too)
(``rliable.metrics.probability_of_improvement``, computed by the vectorised twin
``probability_of_improvement`` below; interval by rliable's independent stratified bootstrap);
a headline table first, of the committed agent per env (``agents/trained/<id>``, found among the
collected runs by its configuration and seed) against the goal; figures: the IQM intervals and the
return performance profiles (``library.create_performance_profile``,
``plot_utils``).

rliable's axes: rows are runs (training seeds; a deterministic baseline is a single run), columns
are the test episodes, treated as rliable's tasks (the same seeds for every controller). The IQM
interval bootstraps runs within each episode *and* the episodes (``task_bootstrap=True``), so a
single-run baseline gets the episode spread; rliable's paired bootstrap for the probability of
improvement resamples runs only, so against a single-run baseline its interval is the agents'
run spread alone.
"""

from __future__ import annotations

import argparse
import csv
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

from trailer_gym.rl import protocol

GOAL_POI = 0.9  # an agent "beats" a baseline with P(improvement) of at least this (and no more failures)
README_BEGIN, README_END = "<!-- results:begin (python -m trailer_gym.rl.report) -->", "<!-- results:end -->"
METRICS = ("peak_roll_deg", "peak_yaw_deg", "peak_ltr", "settling_time_s", "mean_speed", "effort")
COLUMNS = ("seed", "return", "failed", "cause") + METRICS
PREFIX = "trailer_gym/"


def env_folder(env_id: str) -> str:
    """``trailer_gym/TrailerSpeed-v0`` -> ``TrailerSpeed-v0``."""
    return env_id.split("/")[-1]


# ---------------------------------------------------------------------------------------- writing
def write_run(results: str | Path, env_id: str, controller: str, run_seed: int, seeds, returns, failed, causes,
              metrics: dict, config: dict | None = None) -> Path:
    """Write one run's summary (CSV, one row per episode) and its config.yml; returns the CSV path."""
    if not (isinstance(run_seed, (int, np.integer)) and run_seed >= 0):
        raise ValueError(f"run_seed must be an integer >= 0, got {run_seed!r}")
    if not controller or "/" in controller or controller.startswith("."):
        raise ValueError(f"controller must be a folder name without '/', got {controller!r}")
    seeds = [int(s) for s in seeds]
    folder = Path(results) / env_folder(env_id) / controller
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{int(run_seed)}.csv"
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for i, s in enumerate(seeds):
            w.writerow([s, repr(float(returns[i])), int(bool(failed[i])), causes[i] or ""]
                       + [repr(float(metrics[m][i])) for m in METRICS])
    cfg = {"env_id": env_id if env_id.startswith(PREFIX) else PREFIX + env_id, "controller": controller,
           "run_seed": int(run_seed), "episodes": len(seeds), "first_seed": seeds[0], "last_seed": seeds[-1],
           **(config or {})}
    (folder / f"{int(run_seed)}.config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return path


def collect(env_id: str, spec: str, results: str | Path = "agents/results", run_seed: int = 0, seeds=None,
            env_kwargs: dict | None = None) -> Path:
    """Evaluate one controller (baseline name or ``LABEL=run folder``) on the test block, write its summary."""
    from trailer_gym.rl.baselines import KNOWS, ORACLES, is_baseline
    from trailer_gym.rl.config import canonical_id
    from trailer_gym.rl.evaluation import rollout
    from trailer_gym.rl.metrics import episode_metrics
    from trailer_gym.rl.selection import validation_score

    env_id = canonical_id(env_id)
    seeds = list(protocol.TEST_SEEDS if seeds is None else seeds)
    ro, ctl = rollout(env_id, spec, seeds, env_kwargs=env_kwargs)
    m = episode_metrics(ro)
    label, _, target = spec.partition("=") if "=" in spec and not spec.startswith("constant:") else ("", "", spec)
    baseline = is_baseline(target)
    name = label or (target.replace(":", "_") if baseline else Path(target).name)
    config = {"spec": spec, "kind": "oracle" if target in ORACLES else ("baseline" if baseline else "agent"),
              "knows": KNOWS.get(target, "the observation (a trained policy)" if not baseline else "nothing"),
              "env_kwargs": env_kwargs or {}, "label": getattr(ctl, "name", name)}
    if not baseline:
        if ctl.residual_settings is not None:
            s = ctl.residual_settings
            config["knows"] = (f"the observation + what its base {s.base} knows ({KNOWS.get(s.base, 'nothing')}): "
                               "a residual policy" + (", seeing its base's action and memory (residual_observe)"
                                                      if s.observe else "")
                               + (", never braking less than its base (residual_shield)" if s.shield else "")
                               + (", correcting it only until it latches (residual_until_latch)"
                                  if s.until_latch else "")
                               + (", correcting it only once it has felt the bump (residual_from_rocked)"
                                  if s.from_rocked else ""))
        if ctl.n_stack > 1:
            config["knows"] += f", seeing its latest {ctl.n_stack} observations side by side (frame_stack)"
        config["model"] = str(target)
        config["trained_config"] = getattr(ctl, "config", {}) or {}
        if (Path(target) / "evaluations.npz").is_file():  # lets selection rank this run once its folder is gone
            config["validation_score"] = validation_score(target)
    return write_run(results, env_id, name, run_seed, seeds, ro.returns, ro.failed, ro.causes, m, config)


# ---------------------------------------------------------------------------------------- reading
def load_run(path: str | Path) -> dict:
    path = Path(path)
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows or set(COLUMNS[:4]) - set(rows[0]):
        raise ValueError(f"{path}: not a run summary (needs columns {', '.join(COLUMNS[:4])})")
    cfg_path = path.with_suffix(".config.yml")
    cfg = yaml.safe_load(cfg_path.read_text()) if cfg_path.exists() else {}
    return {"seeds": np.array([int(r["seed"]) for r in rows]),
            "return": np.array([float(r["return"]) for r in rows]),
            "failed": np.array([int(r["failed"]) for r in rows], bool),
            "config": cfg or {}, "path": path}


def load_results(results: str | Path) -> dict[str, dict[str, list[dict]]]:
    """{env folder: {controller: [run, ...]}} of every ``<env>/<controller>/<seed>.csv`` under ``results``."""
    results = Path(results)
    if not results.is_dir():
        raise FileNotFoundError(f"--results: no folder {results}")
    out: dict[str, dict[str, list[dict]]] = {}
    for csv_path in sorted(results.glob("*/*/*.csv")):
        env, ctl = csv_path.parent.parent.name, csv_path.parent.name
        out.setdefault(env, {}).setdefault(ctl, []).append(load_run(csv_path))
    if not out:
        raise FileNotFoundError(f"--results: no summaries <env>/<controller>/<seed>.csv under {results}")
    return out


def score_matrix(runs: list[dict], key: str = "return") -> tuple[np.ndarray, np.ndarray]:
    """(runs x episodes) scores and the episode seeds, all runs on the same seeds (else an error)."""
    seeds = runs[0]["seeds"]
    for r in runs[1:]:
        if not np.array_equal(r["seeds"], seeds):
            raise ValueError(f"{r['path']}: episode seeds differ from {runs[0]['path']} (every run must use the "
                             "same test block)")
    return np.stack([r[key] for r in runs]).astype(float), seeds


def observes_at_least(agent: list[dict], baseline: list[dict]) -> bool:
    """Whether the agent's test episodes ran with every env setting the baseline's did (``env_kwargs``
    of the collect, e.g. ``observe_distance``): a baseline that observes more is not a fair one for it."""
    given = agent[0]["config"].get("env_kwargs") or {}
    return all(k in given and given[k] == v for k, v in (baseline[0]["config"].get("env_kwargs") or {}).items())


def kind(name: str, runs: list[dict]) -> str:
    from trailer_gym.rl.baselines import ORACLES, is_baseline

    k = runs[0]["config"].get("kind")
    if k:
        return k
    return "oracle" if name in ORACLES else ("baseline" if is_baseline(name) else "agent")


# ---------------------------------------------------------------------------------------- statistics
def iqm(scores: np.ndarray) -> float:
    from rliable import metrics

    return float(metrics.aggregate_iqm(np.asarray(scores, float)))


def interval_estimates(scores: dict, metric, reps: int, seed: int, **kwargs):
    """rliable's ``library.get_interval_estimates``, reproducible: its stratified bootstrap draws from
    numpy's global generator, the arch bootstrap under it from ``random_state``; both are seeded."""
    from rliable import library

    np.random.seed(seed)
    return library.get_interval_estimates(scores, metric, reps=reps, random_state=np.random.RandomState(seed), **kwargs)


def iqm_intervals(score_dict: dict[str, np.ndarray], reps: int = 2_000, seed: int = 0):
    """{name: IQM}, {name: (low, high)}: rliable's stratified bootstrap over runs and episodes.

    Each controller draws from its own generator, seeded alike, so that its interval depends on its
    scores only (one shared stream would shift every later row's interval when a row is added)."""
    from rliable import metrics

    point, ci = {}, {}
    for name, scores in score_dict.items():
        p, c = interval_estimates({name: np.asarray(scores, float)}, lambda x: np.array([metrics.aggregate_iqm(x)]),
                                  reps, seed, task_bootstrap=True)
        point[name], ci[name] = float(p[name][0]), (float(c[name][0, 0]), float(c[name][1, 0]))
    return point, ci


def probability_of_improvement(scores_x: np.ndarray, scores_y: np.ndarray) -> float:
    """rliable's ``metrics.probability_of_improvement``, vectorised: per task (column) the Mann-Whitney
    U of X's runs over Y's divided by the number of run pairs, i.e. P(X > Y) with ties counted 1/2,
    averaged over tasks (NaN where a score is NaN, as scipy's). The library calls scipy's
    ``mannwhitneyu`` once per task and bootstrap draw: nine tenths of the report's time."""
    x, y = np.asarray(scores_x, float), np.asarray(scores_y, float)
    if np.isnan(x).any() or np.isnan(y).any():
        return math.nan
    xi, yk = x[:, None, :], y[None, :, :]  # (runs_x, runs_y, tasks)
    per_task = ((xi > yk).sum(axis=(0, 1)) + 0.5 * (xi == yk).sum(axis=(0, 1))) / (x.shape[0] * y.shape[0])
    return float(np.mean(per_task))


def improvement(x: np.ndarray, y: np.ndarray, reps: int = 200, seed: int = 0) -> tuple[float, float, float]:
    """Probability of improvement P(X > Y) (ties count 1/2) and its 95 % interval (rliable's bootstrap)."""
    point, ci = interval_estimates({"x,y": [np.asarray(x, float), np.asarray(y, float)]},
                                   probability_of_improvement, reps, seed)
    p = float(np.asarray(point["x,y"]).reshape(-1)[0])
    lo, hi = (float(v) for v in np.asarray(ci["x,y"]).reshape(-1)[:2])
    return p, lo, hi


# ---------------------------------------------------------------------------------------- the report
def _fmt(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{x:.4g}"


def shown_in_figures(scores: dict[str, np.ndarray], point: dict[str, float]) -> list[str]:
    """The controllers the figures draw: all but ``none`` (the uncontrolled vehicle) where its IQM lies
    farther outside the others' score range than that range is wide. Drawn, it would squeeze every
    other curve into a sliver of the axis (on the damper: IQM about -5700, the other controllers'
    episodes between -27 and 0); the tables keep it."""
    others = [n for n in scores if n != "none"]
    if "none" not in scores or not others:
        return list(scores)
    pooled = np.concatenate([scores[n].ravel() for n in others])
    lo, hi = float(np.nanmin(pooled)), float(np.nanmax(pooled))
    outside = max(lo - point["none"], point["none"] - hi, 0.0)
    return others if outside > hi - lo else list(scores)


def report_env(env: str, controllers: dict[str, list[dict]], out: Path, reps: int = 2_000,
               poi_reps: int = 200) -> dict:
    """The markdown table and the figures of one env; returns the numbers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rliable import library, plot_utils

    scores, seeds = {}, None
    for name, runs in controllers.items():
        scores[name], s = score_matrix(runs)
        if seeds is not None and not np.array_equal(s, seeds):
            raise ValueError(f"{env}/{name}: episode seeds differ from the other controllers' (same test block "
                             "for every controller)")
        seeds = s
    kinds = {n: kind(n, r) for n, r in controllers.items()}
    order = {"agent": 0, "baseline": 1, "oracle": 2}
    controllers = dict(sorted(controllers.items(), key=lambda kv: (order.get(kinds[kv[0]], 3), kv[0])))
    scores = {n: scores[n] for n in controllers}
    point, ci = iqm_intervals(scores, reps)
    rows = {}
    for name, runs in controllers.items():
        failed = np.concatenate([r["failed"] for r in runs])
        k, n = int(failed.sum()), int(failed.size)
        lo, hi = protocol.wilson(k, n)
        rows[name] = {"kind": kinds[name], "runs": len(runs), "episodes": len(seeds), "iqm": point[name],
                      "iqm_low": ci[name][0], "iqm_high": ci[name][1], "failures": k, "pairs": n,
                      "failure_rate": k / n, "failure_low": lo, "failure_high": hi}
    agents = [n for n in controllers if kinds[n] == "agent"]
    baselines = [n for n in controllers if kinds[n] == "baseline"]
    fair_for = {a: [b for b in baselines if observes_at_least(controllers[a], controllers[b])] for a in agents}
    poi = {(a, b): improvement(scores[a], scores[b], poi_reps) for a in agents for b in fair_for[a]}

    lines = [f"### {env}: {len(seeds)} test episodes, seeds {seeds[0]}..{seeds[-1]}", "",
             "| controller | kind | runs | IQM return [95 % CI] | failure % [95 % Wilson] |", "|---|---|---|---|---|"]
    for name, r in rows.items():
        lines.append(f"| {name} | {r['kind']} | {r['runs']} | {_fmt(r['iqm'])} [{_fmt(r['iqm_low'])}, "
                     f"{_fmt(r['iqm_high'])}] | {100 * r['failure_rate']:.3g} [{100 * r['failure_low']:.2g}, "
                     f"{100 * r['failure_high']:.2g}] ({r['failures']}/{r['pairs']}) |")
    if poi:
        lines += ["", "| agent | over baseline | P(agent > baseline) [95 % CI] |", "|---|---|---|"]
        for (a, b), (p, lo, hi) in poi.items():
            lines.append(f"| {a} | {b} | {p:.3f} [{lo:.3f}, {hi:.3f}] |")
    verdicts = {}
    for a in agents:
        fair = fair_for[a]
        if fair:
            worst = min(fair, key=lambda b: poi[(a, b)][0])
            safest = min(fair, key=lambda b: rows[b]["failure_rate"])
            won = poi[(a, worst)][0] >= GOAL_POI and rows[a]["failure_rate"] <= rows[safest]["failure_rate"]
            verdicts[a] = {"worst": worst, "poi": poi[(a, worst)], "safest": safest, "met": won, "oracle_ratio": None}
            lines += ["", f"**{a}: {'beats' if won else 'does not beat'} every baseline** (goal: P(improvement) >= "
                          f"{GOAL_POI} over each, failure rate no higher than the safest's): lowest P = "
                          f"{poi[(a, worst)][0]:.3f} (over {worst}); failures {100 * rows[a]['failure_rate']:.3g} % "
                          f"against {100 * rows[safest]['failure_rate']:.3g} % ({safest})."]
        for o in (n for n in controllers if kinds[n] == "oracle"):
            if rows[o]["iqm"] < 0 and rows[a]["iqm"] < 0:  # penalties only (the damper): how many times the oracle's
                ratio = rows[a]["iqm"] / rows[o]["iqm"]
                if a in verdicts:
                    verdicts[a]["oracle_ratio"] = (o, ratio)
                lines.append(f"Gap to the oracle {o}: {a}'s IQM penalty is {ratio:.2f} "
                             f"times {o}'s ({_fmt(rows[a]['iqm'])} against {_fmt(rows[o]['iqm'])}).")
    lines += ["", "IQM over runs x episodes with rliable's stratified bootstrap (runs within episodes, and "
              "episodes); failure rate pooled over runs x episodes with the Wilson score interval; "
              "probability of improvement per episode (Mann-Whitney over runs), averaged over episodes. "
              "A deterministic baseline is one run; oracle rows know the true vehicle and get no "
              "improvement column."]
    unfair = sorted({b for a in agents for b in baselines if b not in fair_for[a]})
    if unfair:
        lines += ["", "Baselines that observe more than some agents are compared only with the agents whose test "
                  "episodes ran with the same env settings: " + "; ".join(
                      f"{b} ({controllers[b][0]['config'].get('env_kwargs')})" for b in unfair) + "."]
    names = shown_in_figures(scores, point)
    for n in (n for n in scores if n not in names):
        lines += ["", f"The figures leave out {n} (IQM {_fmt(point[n])}): it lies farther outside the other "
                  "controllers' returns than their range is wide."]
    text = "\n".join(lines) + "\n"
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{env}.md").write_text(text)
    with open(out / f"{env}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        keys = list(next(iter(rows.values())))
        w.writerow(["controller"] + keys)
        for name, r in rows.items():
            w.writerow([name] + [r[k] for k in keys])

    point_arr = {n: np.array([point[n]]) for n in names}
    ci_arr = {n: np.array([[ci[n][0]], [ci[n][1]]]) for n in names}
    fig, axes = plot_utils.plot_interval_estimates(point_arr, ci_arr, metric_names=["IQM return"],
                                                   algorithms=names, xlabel="return",
                                                   subfigure_width=4.0, row_height=0.5)
    fig.savefig(out / f"{env}_iqm.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    allv = np.concatenate([scores[n].ravel() for n in names])
    taus = np.linspace(np.nanmin(allv), np.nanmax(allv), 81)
    prof, prof_ci = library.create_performance_profile({n: scores[n] for n in names}, taus, reps=reps)
    fig, ax = plt.subplots(figsize=(6, 4))
    colors = {n: plt.cm.tab20(i % 20) for i, n in enumerate(names)}  # tab10 alone runs out at 11 controllers
    plot_utils.plot_performance_profiles(prof, taus, performance_profile_cis=prof_ci, xlabel=r"return $\tau$",
                                         ax=ax, colors=colors)
    from matplotlib.lines import Line2D

    ax.legend([Line2D([0], [0], color=colors[n]) for n in names], names, fontsize=7)
    fig.savefig(out / f"{env}_profile.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return {"rows": rows, "poi": poi, "verdicts": verdicts, "text": text}


def committed_label(controllers: dict[str, list[dict]], trained: str | Path) -> tuple[str, int] | None:
    """(results label, run seed) of the committed agent in folder ``trained`` (``agents/trained/<id>``): the
    agent whose collected runs include one trained with the committed config.yml's configuration and seed
    (``selection.configuration``); None when it has no config.yml or no collected run matches."""
    from trailer_gym.rl.selection import configuration

    path = Path(trained) / "config.yml"
    if not path.is_file():
        return None
    config = yaml.safe_load(path.read_text()) or {}
    key = (configuration(config), config.get("seed"))
    for label, runs in controllers.items():
        for run in runs:
            trained_config = run["config"].get("trained_config")
            if trained_config and (configuration(trained_config), trained_config.get("seed")) == key:
                return label, int(run["config"]["run_seed"])  # write_run always records it
    return None


def headline(reports: dict[str, dict], committed: dict[str, tuple[str, int]]) -> str:
    """One row per env with a committed agent: its configuration's numbers against the goal."""
    lines = ["### The committed agents against the goal", "",
             f"Goal: P(improvement) >= {GOAL_POI} over every fair baseline, and a failure rate no higher than the "
             "safest fair baseline's. Each row pools every collected run of the committed agent's configuration "
             "(its training seeds; the committed model is the one of them chosen on the validation block, "
             "`agents/trained/<id>/selection.md`); the tables below give every controller.", "",
             "| env | committed agent (its seed) | runs | IQM return [95 % CI] | lowest P(improvement) [95 % CI] "
             "| failures: agent / safest baseline | gap to the oracle | goal |", "|---|---|---|---|---|---|---|---|"]
    met = shown = 0
    for env, (label, seed) in committed.items():
        r, v = reports[env]["rows"][label], reports[env]["verdicts"].get(label)
        if v is None:
            continue
        safest = reports[env]["rows"][v["safest"]]
        p, lo, hi = v["poi"]
        gap = "" if v["oracle_ratio"] is None else f"{v['oracle_ratio'][1]:.2f}x {v['oracle_ratio'][0]}'s penalty"
        met, shown = met + v["met"], shown + 1
        lines.append(f"| {env} | {label} ({seed}) | {r['runs']} | {_fmt(r['iqm'])} [{_fmt(r['iqm_low'])}, "
                     f"{_fmt(r['iqm_high'])}] | {p:.2f} [{lo:.2f}, {hi:.2f}] over {v['worst']} | "
                     f"{100 * r['failure_rate']:.3g} % / {100 * safest['failure_rate']:.3g} % ({v['safest']}) | "
                     f"{gap} | {'met' if v['met'] else 'not met'} |")
    return "\n".join(lines + ["", f"The goal is met on {met} of these {shown} ids."]) + "\n"


def report(results: str | Path = "agents/results", out: str | Path = "docs/results", reps: int = 2_000,
           poi_reps: int = 200, readme: str | Path | None = None, workers: int = 1,
           trained: str | Path | None = None) -> str:
    """Aggregate every env under ``results``; writes ``<out>/<env>.md/.csv/_iqm.png/_profile.png``,
    ``<out>/README.md`` (all envs) and, given ``readme``, that file's results block; returns the markdown.
    Given ``trained`` (``agents/trained``), a headline table of the committed agents (``committed_label``)
    comes first. ``workers`` > 1 reports that many envs at a time in worker processes (each env's
    bootstraps have their own fixed seeds, so the output does not depend on it)."""
    for label, value, low in (("reps", reps, 10), ("poi_reps", poi_reps, 10), ("workers", workers, 1)):
        if not (isinstance(value, int) and value >= low):
            raise ValueError(f"{label} must be an integer >= {low}, got {value!r}")
    out = Path(out)
    per_env = load_results(results)
    jobs = [(env, ctls, out, reps, poi_reps) for env, ctls in per_env.items()]
    if workers == 1:
        reports = [report_env(*job) for job in jobs]
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            reports = list(pool.map(report_env, *zip(*jobs)))
    texts = {env: rep["text"] for env, rep in zip(per_env, reports)}
    committed = {} if trained is None else {
        env: found for env in per_env if (found := committed_label(per_env[env], Path(trained) / env))}
    top = headline(dict(zip(per_env, reports)), committed) if committed else ""
    text = "\n".join(([top] if top else []) + list(texts.values()))
    (out / "README.md").write_text("# Benchmark results (python -m trailer_gym.rl.report)\n\n" + text)
    if readme is not None:
        update_readme(readme, texts, out, top)
    return text


def update_readme(readme: str | Path, texts: dict[str, str], out: str | Path, top: str = "") -> None:
    """Replace the results block of ``readme`` (between README_BEGIN and README_END) by ``top`` and each
    env's table and figures (figure paths relative to the README)."""
    readme = Path(readme)
    old = readme.read_text()
    if README_BEGIN not in old or README_END not in old:
        raise ValueError(f"{readme} has no results block: add the lines {README_BEGIN} and {README_END}")
    figures = Path(out).resolve()
    if figures.is_relative_to(readme.resolve().parent):
        figures = figures.relative_to(readme.resolve().parent)
    blocks = [f"{text.rstrip()}\n\n![IQM intervals, {env}]({figures / (env + '_iqm.png')}) "
              f"![performance profiles, {env}]({figures / (env + '_profile.png')})\n" for env, text in texts.items()]
    blocks = ([top] if top else []) + blocks
    head, rest = old.split(README_BEGIN, 1)
    readme.write_text(head + README_BEGIN + "\n\n" + "\n".join(blocks) + "\n" + README_END + rest.split(README_END, 1)[1])


def main(argv: list[str] | None = None) -> str:
    p = argparse.ArgumentParser(prog="python -m trailer_gym.rl.report", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--results", default="agents/results", help="folder of <env>/<controller>/<seed>.csv summaries")
    p.add_argument("--out", default="docs/results", help="where the tables and figures go")
    p.add_argument("--reps", type=int, default=2_000, help="bootstrap resamples of the IQM and the profiles (>= 10)")
    p.add_argument("--poi-reps", type=int, default=200,
                   help="bootstrap resamples of each probability of improvement (>= 10; ~40 ms each on 100 episodes)")
    p.add_argument("--workers", type=int, default=1, help="envs reported at a time, in worker processes (>= 1)")
    p.add_argument("--trained", default="agents/trained",
                   help="folder of the committed agents (<id>/config.yml), for the headline table")
    p.add_argument("--readme", default=None,
                   help="also rewrite this README's results block (between its results:begin/end markers)")
    p.add_argument("--collect", action="store_true", help="evaluate --model on the test block and write summaries")
    p.add_argument("--env", default=None, help="(--collect) env id")
    p.add_argument("--model", nargs="*", default=[], help="(--collect) baseline names or LABEL=run folders")
    p.add_argument("--run-seed", type=int, default=0, help="(--collect) the training seed of the model (>= 0)")
    p.add_argument("--env-kwargs", default=None, help="(--collect) YAML dict of env arguments")
    args = p.parse_args(argv)
    for flag, value in (("--reps", args.reps), ("--poi-reps", args.poi_reps)):
        if value < 10:
            p.error(f"argument {flag}: must be >= 10, got {value}")
    if args.workers < 1:
        p.error(f"argument --workers: must be >= 1, got {args.workers}")
    if args.collect:
        if not args.env or not args.model:
            p.error("--collect needs --env ID and --model NAME ...")
        if args.run_seed < 0:
            p.error(f"argument --run-seed: must be >= 0, got {args.run_seed}")
        kw = yaml.safe_load(args.env_kwargs) if args.env_kwargs else None
        paths = [collect(args.env, m, args.results, args.run_seed, env_kwargs=kw) for m in args.model]
        text = "\n".join(str(x) for x in paths)
        print(text)
        return text
    try:
        text = report(args.results, args.out, args.reps, args.poi_reps, args.readme, args.workers, args.trained)
    except (FileNotFoundError, ValueError) as exc:
        p.exit(2, f"python -m trailer_gym.rl.report: error: {exc}\n")
    print(text)
    return text


if __name__ == "__main__":
    main()
