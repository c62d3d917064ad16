"""The figure CLI (python -m trailer_gym.figures) draws nine valid PNGs; --quick keeps it fast; the scenarios are what
the figures claim."""

import math

import pytest

pytest.importorskip("matplotlib")

from trailer_gym.figures.__main__ import main  # noqa: E402
from trailer_gym.suitcase import basin  # noqa: E402
from trailer_gym.trailer import sweeps  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
NAMES = ("fig2a_suitcase_rocking.png", "fig2b_suitcase_basin.png", "fig5a_stiffness.png", "fig5b_speed.png",
         "fig6_rocking.png", "fig7a_bifurcation.png", "fig7b_ef_chart.png", "fig7a_continuation.png",
         "fig7c_criticality.png")


def test_quick_cli_writes_all_valid_pngs(tmp_path):
    paths = main(["--out", str(tmp_path), "--quick"])
    assert sorted(p.name for p in paths) == sorted(NAMES)
    for name in NAMES:
        path = tmp_path / name
        assert path.is_file(), name
        data = path.read_bytes()
        assert data[:8] == PNG_SIGNATURE, name
        assert data[12:16] == b"IHDR", name
        width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
        assert width >= 400 and height >= 300, (name, width, height)
        assert len(data) > 20_000, (name, len(data))  # a drawn figure, not an empty canvas
        assert data[-8:-4] == b"IEND", name


def test_only_option_and_return_value(tmp_path):
    paths = main(["--out", str(tmp_path / "sub"), "--quick", "--only", "fig5b"])
    assert [p.name for p in paths] == ["fig5b_speed.png"]
    assert paths[0].read_bytes()[:8] == PNG_SIGNATURE


def test_scenarios_are_what_the_figures_claim():
    """Fig. 6 is linearly unstable (growing rocking); Fig. 7a's k has a linear instability window."""
    from trailer_gym.trailer import analysis

    p6 = sweeps.fig6_params()
    assert math.isinf(p6.k1) and p6.k == 75000.0
    assert analysis.rightmost_root(p6, sweeps.FIG6["speed"]).real > 0
    assert analysis.rightmost_root(p6.replace(c=6000.0), sweeps.FIG6["speed"]).real < 0
    windows = analysis.unstable_speed_range(sweeps.fig7a_params(), sweeps.FIG7A["v_min"], sweeps.FIG7A["v_max"])
    assert len(windows) == 1
    lo, hi = windows[0]
    assert sweeps.FIG7A["v_min"] < lo < hi < sweeps.FIG7A["v_max"]


def test_suitcase_scenarios_are_what_the_figures_claim():
    """Fig. 2a: the default suitcase rocks over the 45 mm cylinder and settles at the survive speed, overturns at the
    overturn speed; the plotted road under the left wheel peaks at d0 (and stays flat under the right one)."""
    p = basin.fig2_params()
    assert basin.FIG2A["d0"] <= basin.largest_obstacle(p)  # inside the range that suitcase.basin searches
    ok = basin.fig2a_run(basin.FIG2A["survive_speed"])
    assert ok.status == "ok" and ok.mode[-1] == 3  # both wheels down again
    kinds = [e.kind for e in ok.events]
    assert kinds.count("impact") >= 4 and {e.wheel for e in ok.events if e.kind == "impact"} == {"left", "right"}
    assert 0.5 < basin.settle_time(ok) < basin.FIG2A["t_end"]
    road = basin.road_under_wheels(ok, p, basin.fig2a_obstacle())
    assert road[:, 0].max() == 0.0
    assert road[:, 1].max() == pytest.approx(basin.FIG2A["d0"], abs=1e-4)
    bad = basin.fig2a_run(basin.FIG2A["overturn_speed"])
    assert bad.status == "overturned" and bad.status_time < basin.FIG2A["t_end"] and basin.settle_time(bad) is None


def test_missing_matplotlib_names_the_extra(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)  # makes the lazy import fail
    with pytest.raises(ImportError, match=r"pip install trailer_gym\[plots\]"):
        main(["--out", str(tmp_path), "--quick", "--only", "fig5b"])
    assert not (tmp_path / "fig5b_speed.png").exists()

