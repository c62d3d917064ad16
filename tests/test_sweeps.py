"""trailer_gym.trailer.sweeps: chunked brute-force sweeps give the same bits whatever the chunking and the executor;
failing chunks are reported after the others finished; trailer_gym never imports Ray."""

import math
import subprocess
import sys

import numpy as np
import pytest

from trailer_gym import TrailerParams, initial_state, simulate
from trailer_gym.trailer import sweeps
from trailer_gym.suitcase import SuitcaseParams
from trailer_gym.suitcase import basin
from trailer_gym.suitcase.basin import critical_obstacle, survives


def same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape and a.dtype == b.dtype
    assert a.tobytes() == b.tobytes()


def reversed_executor(fn, arg_tuples):
    """A stand-in for a distributed executor: runs the chunks in another order (results returned in order)."""
    out = [None] * len(arg_tuples)
    for i in reversed(range(len(arg_tuples))):
        out[i] = fn(*arg_tuples[i])
    return out


def test_chunks():
    assert sweeps.chunks(5, 2) == [slice(0, 2), slice(2, 4), slice(4, 5)]
    assert sweeps.chunks(0, 3) == []
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="chunk_size"):
            sweeps.chunks(4, bad)


def test_nonlinear_chart_64_points_is_chunking_and_executor_invariant():
    """The 64-point (v, k) chart the cluster test runs: bit-equal for chunks of 64 (one kernel call, the
    parallel kernel), 8 and 5, and in another order; each point equals its own single simulate()."""
    p = TrailerParams()
    kw = dict(phi0_deg=2.0, t_settle=3.0, window=1.0, dt=4e-3)
    vs, ks = np.linspace(8.0, 30.0, 8), np.linspace(3e4, 1.5e5, 8)
    ref = sweeps.nonlinear_chart(p, "v", vs, "k", ks, chunk_size=64, **kw)
    assert ref["amp"].shape == (8, 8) and ref["status"].shape == (8, 8)
    for chunk, ex in ((8, None), (5, reversed_executor), (64, "serial")):
        out = sweeps.nonlinear_chart(p, "v", vs, "k", ks, chunk_size=chunk, executor=ex, **kw)
        for key in ("amp", "lift"):
            same_bits(out[key], ref[key])
        assert out["status"].tolist() == ref["status"].tolist()
    i, j = 5, 3
    res = simulate(p.replace(k=float(ks[i])), kw["t_settle"], dt=kw["dt"], x0=initial_state(vs[j], phi=math.radians(2.0)))
    amp, _ = sweeps.steady_amplitude(res, kw["window"], p.static_wheel_load)
    assert res.status == ref["status"][i, j] and amp == ref["amp"][i, j]
    # the physics: below k_cr1 (~30.7 kN/m, rigid-hitch value) or in the linear window the kick grows
    assert np.nanmax(ref["amp"]) > 2.0 and np.nanmin(ref["amp"]) < 2.0


def test_chart_axis_names_are_checked():
    with pytest.raises(ValueError, match="axis 'spring'"):
        sweeps.nonlinear_chart(TrailerParams(), "v", [10.0], "spring", [1.0])


def test_fresh_starts_and_sweeps_invariant():
    p = TrailerParams().replace(k=75000.0)
    speeds = np.array([6.0, 12.0, 20.0, 30.0, 46.0])
    a = sweeps.fresh_starts(p, speeds, (1.0, 12.0), 3.0, 1.0, 4e-3)
    b = sweeps.fresh_starts(p, speeds, (1.0, 12.0), 3.0, 1.0, 4e-3, chunk_size=3, executor=reversed_executor)
    assert len(a) == 10 and [r[:3] for r in a] == [r[:3] for r in b]
    same_bits([r[3] for r in a], [r[3] for r in b])
    up = sweeps.bifurcation_sweeps(p, speeds, 2.0, 1.0, 4e-3, 0.5, 20.0)
    up2 = sweeps.bifurcation_sweeps(p, speeds, 2.0, 1.0, 4e-3, 0.5, 20.0, executor=reversed_executor)
    for name in ("up", "down"):
        same_bits(up[name]["amp"], up2[name]["amp"])
        assert up[name]["status"] == up2[name]["status"] and all(up[name]["status"])
    assert up["down"]["amp"][-1] > 5.0  # the down-sweep starts from 20 deg roll at the highest speed


def test_linear_charts_invariant():
    p = TrailerParams()
    es, fs = np.array([-0.5, 1.0, 2.5]), np.array([0.25, 1.0])
    chart = sweeps.stability_chart(p, es, fs, np.linspace(1.0, 40.0, 8), chunk_size=4)
    same_bits(chart, sweeps.stability_chart(p, es, fs, np.linspace(1.0, 40.0, 8), chunk_size=1,
                                            executor=reversed_executor))
    assert chart[1, 1] > 0  # the default (1, 1) is unstable for some speed (Fig. 5b)
    crit = sweeps.criticality_chart(p, es, fs, 1.0, 60.0, 1.0, chunk_size=2, executor=reversed_executor)
    assert crit["kind"].tolist() == [[2, 0, 0], [1, 1, 0]]  # as unchunked below


def test_suitcase_basin_matches_the_suitcase_module():
    p = SuitcaseParams()
    speeds = [1.5, 2.5]
    out = basin.chunked_basin_boundary(p, speeds, chunk_size=1, executor=reversed_executor, tol=2e-3, t_end=2.0)
    assert out.tolist() == [critical_obstacle(p, v, tol=2e-3, t_end=2.0) for v in speeds]
    same_bits(out, basin.basin_boundary(p, speeds, tol=2e-3, t_end=2.0))
    grid = basin.survival_grid(p, speeds, [0.002, 0.04], chunk_size=3, t_end=2.0)
    assert grid.tolist() == [[survives(p, v, d, t_end=2.0) for d in (0.002, 0.04)] for v in speeds]
    assert grid[:, 0].all() and not grid[:, 1].any()


def test_criticality_chart_marks_the_subcritical_corner():
    """Two cells checked by hand elsewhere (tests/test_hopf.py): (e, f) = (-0.5, 0.25) m is subcritical, the
    default (1, 1) m supercritical; far forward (e = 2.5 m) there is no Hopf point."""
    chart = sweeps.criticality_chart(TrailerParams(), np.array([-0.5, 1.0, 2.5]), np.array([0.25, 1.0]), 1.0, 60.0, 1.0)
    assert chart["kind"].tolist() == [[2, 0, 0], [1, 1, 0]]
    assert chart["l1_low"][0, 0] > 0 > chart["l1_low"][1, 1]
    assert 4.0 < chart["v_low"][0, 0] < 5.0 and chart["v_low"][1, 1] == pytest.approx(10.0, abs=0.01)


def _boom(items, fail_at):
    if fail_at in items:
        raise ValueError(f"bad point {fail_at}")
    return [x * 2 for x in items]


def test_a_failing_chunk_is_reported_after_the_others_ran():
    with pytest.raises(sweeps.SweepError, match="1 of 3 sweep chunks failed; chunk 1: ValueError: bad point 3") as err:
        sweeps.run_chunked(_boom, range(6), (3,), chunk_size=2)
    assert err.value.results == [[0, 2], None, [8, 10]]
    assert isinstance(err.value.errors[1], ValueError)
    assert sweeps.run_chunked(_boom, range(6), (99,), chunk_size=4) == [0, 2, 4, 6, 8, 10]


def test_executor_argument():
    assert sweeps.resolve_executor(None) is sweeps.serial
    with pytest.raises(ValueError, match="executor must be"):
        sweeps.resolve_executor("dask")


def test_trailer_gym_never_imports_ray():
    code = ("import sys, trailer_gym, trailer_gym.trailer.sweeps, trailer_gym.figures, trailer_gym.envs; "
            "import gymnasium as gym; gym.make('trailer_gym/TrailerSpeed-v0'); "
            "bad = [m for m in sys.modules if m == 'ray' or m.startswith(('ray.', 'optuna'))]; "
            "assert not bad, bad; print('ok')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
