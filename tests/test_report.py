"""trailer_gym/rl/report.py and trailer_gym/rl/protocol.py on a synthetic fixture of run summaries (fast, no simulation)."""

import numpy as np
import pytest
import yaml

pytest.importorskip("rliable")

from trailer_gym.rl import protocol, report  # noqa: E402

SEEDS = list(protocol.TEST_SEEDS)
N = len(SEEDS)


def _write(root, env, ctl, run_seed, returns, failed=None, kind="baseline"):
    failed = np.zeros(N, bool) if failed is None else failed
    metrics = {m: np.zeros(N) for m in report.METRICS}
    return report.write_run(root, env, ctl, run_seed, SEEDS, returns, failed, ["rolled_over" if f else "" for f in failed],
                            metrics, {"kind": kind})


def test_iqm_of_known_data_and_its_interval_contains_it():
    x = np.arange(1.0, 9.0)[None, :]  # 8 values: the middle half 3, 4, 5, 6
    assert report.iqm(x) == pytest.approx(4.5)
    rng = np.random.default_rng(0)
    scores = {"a": rng.normal(10, 2, size=(5, 40)), "b": rng.normal(0, 1, size=(1, 40))}
    point, ci = report.iqm_intervals(scores, reps=300)
    for k in scores:
        assert ci[k][0] < point[k] < ci[k][1]
        assert point[k] == pytest.approx(report.iqm(scores[k]))
    assert ci["b"][1] < ci["a"][0]  # separated distributions give disjoint intervals


def test_a_controllers_iqm_interval_does_not_depend_on_the_other_rows():
    rng = np.random.default_rng(2)
    a, b = rng.normal(10, 2, size=(3, 40)), rng.normal(0, 1, size=(1, 40))
    _, alone = report.iqm_intervals({"b": b}, reps=300)
    _, beside = report.iqm_intervals({"a": a, "b": b}, reps=300)
    _, before = report.iqm_intervals({"b": b, "a": a}, reps=300)
    assert alone["b"] == beside["b"] == before["b"]


def test_probability_of_improvement():
    rng = np.random.default_rng(1)
    y = rng.normal(0, 1, size=(3, 30))
    p, lo, hi = report.improvement(y + 100.0, y, reps=200)
    assert p == 1.0 and lo == 1.0
    p, lo, hi = report.improvement(y, y, reps=200)
    assert p == pytest.approx(0.5) and lo <= 0.5 <= hi


@pytest.mark.parametrize("runs_x, runs_y", [(1, 1), (10, 1), (3, 10), (4, 4)])
def test_vectorised_probability_of_improvement_equals_rliables(runs_x, runs_y):
    from rliable import metrics

    rng = np.random.default_rng(runs_x * 10 + runs_y)
    x = rng.integers(0, 4, size=(runs_x, 30)).astype(float)  # few values: many ties within and across
    y = rng.integers(0, 4, size=(runs_y, 30)).astype(float)
    y[:, :3] = x[0, :3]  # tasks where the two agree exactly (rliable's 0.5 branch when runs_x == runs_y == 1)
    assert report.probability_of_improvement(x, y) == pytest.approx(metrics.probability_of_improvement(x, y),
                                                                    abs=1e-12)
    assert report.probability_of_improvement(x, x) == 0.5


def test_wilson_and_protocol_blocks():
    lo, hi = protocol.wilson(0, 100)
    assert lo == 0.0 and hi == pytest.approx(0.0370, abs=2e-4)
    with pytest.raises(ValueError, match="failures"):
        protocol.wilson(5, 4)
    blocks = [set(protocol.TRAIN_SEEDS), set(protocol.VALIDATION_SEEDS), set(protocol.TEST_SEEDS)]
    assert not (blocks[0] & blocks[1]) and not (blocks[0] & blocks[2]) and not (blocks[1] & blocks[2])
    assert protocol.TEST_EPISODES == 100 and protocol.block_of(20_000) == "test"
    with pytest.raises(ValueError, match="training block"):
        protocol.check_tuning_seeds([0, 20_001])


def test_report_command_writes_tables_and_figures(tmp_path):
    env = "TrailerSpeed-v0"
    rng = np.random.default_rng(2)
    base = rng.normal(100, 10, N)
    for s in range(3):
        _write(tmp_path / "res", env, "ppo", s, base + 50 + rng.normal(0, 1, N), kind="agent")
    failed = np.zeros(N, bool)
    failed[:7] = True
    _write(tmp_path / "res", env, "brake", 0, base, failed)
    _write(tmp_path / "res", env, "lqr_oracle", 0, base + 80, kind="oracle")
    readme = tmp_path / "README.md"
    readme.write_text(f"# intro\n{report.README_BEGIN}\nold tables\n{report.README_END}\n# after\n")
    text = report.main(["--results", str(tmp_path / "res"), "--out", str(tmp_path / "out"), "--reps", "200",
                        "--poi-reps", "20", "--readme", str(readme)])
    block = readme.read_text()
    assert "old tables" not in block and block.startswith("# intro") and block.endswith("# after\n")
    assert "| ppo | brake | 1.000" in block and f"](out/{env}_iqm.png)" in block  # figures relative to the README
    # the agent wins on return but fails 0 % where brake fails 7 %: it beats every baseline
    assert "**ppo: beats every baseline**" in text
    assert "Gap to the oracle" not in text  # positive returns: no penalty ratio
    out = tmp_path / "out"
    for name in ("README.md", f"{env}.md", f"{env}.csv", f"{env}_iqm.png", f"{env}_profile.png"):
        assert (out / name).exists() and (out / name).stat().st_size > 0, name
    assert "| ppo | agent | 3 |" in text and "| ppo | brake | 1.000" in text
    assert "lqr_oracle" in text and "| ppo | lqr_oracle |" not in text  # no improvement over an oracle
    assert "7 [3.4, 14] (7/100)" in text  # brake: Wilson interval of 7/100
    # a run on other episodes is refused, naming the file
    report.write_run(tmp_path / "bad", env, "x", 0, SEEDS, base, np.zeros(N, bool), [""] * N,
                     {m: np.zeros(N) for m in report.METRICS})
    report.write_run(tmp_path / "bad", env, "x", 1, [s + 1 for s in SEEDS], base, np.zeros(N, bool), [""] * N,
                     {m: np.zeros(N) for m in report.METRICS})
    with pytest.raises(SystemExit):
        report.main(["--results", str(tmp_path / "bad"), "--out", str(tmp_path / "o2"), "--reps", "50"])


def test_a_baseline_that_observes_more_is_compared_only_with_agents_that_observe_as_much(tmp_path):
    env, res = "SuitcaseSpeed-v0", tmp_path / "res"
    for s in range(3):
        _write(res, env, "blind", s, np.full(N, 300.0), kind="agent")
        report.write_run(res, env, "sighted", s, SEEDS, np.full(N, 500.0), np.zeros(N, bool), [""] * N,
                         {m: np.zeros(N) for m in report.METRICS},
                         {"kind": "agent", "env_kwargs": {"observe_distance": True}})
    _write(res, env, "careful", 0, np.full(N, 150.0))
    report.write_run(res, env, "careful_then_fast", 0, SEEDS, np.full(N, 440.0), np.zeros(N, bool), [""] * N,
                     {m: np.zeros(N) for m in report.METRICS},
                     {"kind": "baseline", "env_kwargs": {"observe_distance": True}})
    text = report.main(["--results", str(res), "--out", str(tmp_path / "out"), "--reps", "50", "--poi-reps", "10"])
    assert "| blind | careful | 1.000" in text and "| blind | careful_then_fast |" not in text
    assert "| sighted | careful | 1.000" in text and "| sighted | careful_then_fast | 1.000" in text
    assert "**blind: beats every baseline**" in text  # of those it is fairly compared with
    assert "compared only with the agents whose test episodes ran with the same env settings: " \
           "careful_then_fast ({'observe_distance': True})." in text


def test_a_penalty_agent_gets_its_gap_to_the_oracle_as_a_ratio(tmp_path):
    env = "TrailerHitchDamper-v0"
    for s in range(3):
        _write(tmp_path / "res", env, "sac", s, np.full(N, -5.0), kind="agent")
    _write(tmp_path / "res", env, "on_off", 0, np.full(N, -3.0))
    _write(tmp_path / "res", env, "lqr_oracle", 0, np.full(N, -2.5), kind="oracle")
    text = report.main(["--results", str(tmp_path / "res"), "--out", str(tmp_path / "out"), "--reps", "50",
                        "--poi-reps", "10"])
    assert "**sac: does not beat every baseline**" in text
    assert "sac's IQM penalty is 2.00 times lqr_oracle's" in text


def test_more_controllers_than_ten_colours_still_get_their_figures(tmp_path):
    env = "TrailerHitchDamper-v0"
    rng = np.random.default_rng(3)
    for i in range(12):  # the damper has 13 rows
        _write(tmp_path / "res", env, f"c{i}", 0, rng.normal(-3.0 - i, 0.5, N))
    report.main(["--results", str(tmp_path / "res"), "--out", str(tmp_path / "out"), "--reps", "20",
                 "--poi-reps", "10"])
    assert (tmp_path / "out" / f"{env}_profile.png").stat().st_size > 0


def test_figures_leave_out_an_uncontrolled_row_that_would_squeeze_the_others(tmp_path):
    env = "TrailerHitchDamper-v0"
    rng = np.random.default_rng(4)
    lqr, on_off = rng.normal(-2.5, 0.3, (1, N)), rng.normal(-3.0, 0.3, (1, N))  # the others span about 2
    far, near = np.full((1, N), -5700.0), np.full((1, N), -4.0)
    scores = {"lqr_nominal": lqr, "on_off": on_off}
    point = {n: report.iqm(v) for n, v in scores.items()}
    assert report.shown_in_figures({**scores, "none": far}, {**point, "none": -5700.0}) == ["lqr_nominal", "on_off"]
    assert report.shown_in_figures({**scores, "none": near}, {**point, "none": -4.0})[-1] == "none"  # in range: kept
    assert report.shown_in_figures(scores, point) == ["lqr_nominal", "on_off"]
    for name, v in (("lqr_nominal", lqr), ("on_off", on_off), ("none", far)):
        _write(tmp_path / "res", env, name, 0, v[0])
    text = report.main(["--results", str(tmp_path / "res"), "--out", str(tmp_path / "out"), "--reps", "20",
                        "--poi-reps", "10"])
    assert "| none | baseline | 1 | -5700" in text  # the table keeps it
    assert "The figures leave out none (IQM -5700)" in text


def test_envs_reported_in_worker_processes_give_the_same_report(tmp_path):
    rng = np.random.default_rng(5)
    for env in ("TrailerSpeed-v0", "SuitcaseSpeed-v0"):
        base = rng.normal(100, 10, N)
        for s in range(3):
            _write(tmp_path / "res", env, "ppo", s, base + rng.normal(5, 5, N), kind="agent")
        _write(tmp_path / "res", env, "none", 0, base)
    args = ["--results", str(tmp_path / "res"), "--reps", "50", "--poi-reps", "10"]
    serial = report.main(args + ["--out", str(tmp_path / "one")])
    parallel = report.main(args + ["--out", str(tmp_path / "two"), "--workers", "2"])
    assert parallel == serial and serial.index("TrailerSpeed-v0") > serial.index("SuitcaseSpeed-v0")  # sorted order
    for env in ("TrailerSpeed-v0", "SuitcaseSpeed-v0"):
        assert (tmp_path / "one" / f"{env}.csv").read_text() == (tmp_path / "two" / f"{env}.csv").read_text()
    with pytest.raises(SystemExit):
        report.main(args + ["--out", str(tmp_path / "three"), "--workers", "0"])


def test_the_headline_names_each_committed_agent_and_whether_it_meets_the_goal(tmp_path):
    res, trained = tmp_path / "res", tmp_path / "trained"
    rng = np.random.default_rng(6)
    config = {"env_id": "trailer_gym/TrailerSpeed-v0", "algo": "ppo", "n_timesteps": 1000, "hyperparams": {"a": 1}}
    for env, gain in (("TrailerSpeed-v0", 50.0), ("TrailerHitchDamper-v0", -1.0)):
        base = rng.normal(-3.0 if gain < 0 else 100.0, 0.1, N)
        for s in range(3):
            report.write_run(res, env, "ppo", s, SEEDS, base + gain + rng.normal(0, 0.01, N), np.zeros(N, bool),
                             [""] * N, {m: np.zeros(N) for m in report.METRICS},
                             {"kind": "agent", "trained_config": {**config, "env_id": env, "seed": s}})
        _write(res, env, "rule", 0, base)
        (trained / env).mkdir(parents=True)
        (trained / env / "config.yml").write_text(yaml.safe_dump({**config, "env_id": env, "seed": 2}))
    _write(res, "TrailerHitchDamper-v0", "lqr_oracle", 0, np.full(N, -2.0), kind="oracle")
    (trained / "SuitcaseSpeed-v0").mkdir()  # a committed agent whose runs were never collected: no row
    (trained / "SuitcaseSpeed-v0" / "config.yml").write_text(yaml.safe_dump({**config, "seed": 0}))
    _write(res, "SuitcaseSpeed-v0", "rule", 0, np.full(N, 1.0))
    readme = tmp_path / "README.md"
    readme.write_text(f"{report.README_BEGIN}\n{report.README_END}\n")
    text = report.main(["--results", str(res), "--out", str(tmp_path / "out"), "--reps", "50", "--poi-reps", "10",
                        "--trained", str(trained), "--readme", str(readme)])
    top = text.split("### ")[1]
    assert top.startswith("The committed agents against the goal")
    assert "| TrailerSpeed-v0 | ppo (2) | 3 |" in top and "| 1.00 [1.00, 1.00] over rule | 0 % / 0 % (rule) |  | met |" in top
    assert "| TrailerHitchDamper-v0 | ppo (2) | 3 |" in top and "over rule | 0 % / 0 % (rule) | 2.00x lqr_oracle's penalty | not met |" in top
    assert "SuitcaseSpeed-v0" not in top and "met on 1 of these 2 ids" in top
    assert readme.read_text().index("against the goal") < readme.read_text().index("### SuitcaseSpeed-v0")
    # another seed or configuration is not the committed agent
    (trained / "TrailerSpeed-v0" / "config.yml").write_text(yaml.safe_dump({**config, "seed": 7}))
    assert report.committed_label(report.load_results(res)["TrailerSpeed-v0"], trained / "TrailerSpeed-v0") is None
