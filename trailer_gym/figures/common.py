"""What every figure shares: the resolution settings (full / ``--quick``), the Agg canvas, captions, parameter texts."""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from trailer_gym.trailer.params import TrailerParams
from trailer_gym.trailer.sweeps import FIG7A

PAPER = "Horvath & Takacs 2020"


@dataclass(frozen=True)
class Grids:
    """Resolution of every figure (full or ``--quick``)."""

    n_k: int = 400            # Fig. 5a stiffness samples
    n_v: int = 400            # Fig. 5b / 7a speed samples of the linear curves
    fig7a_dv: float = FIG7A["dv"]
    fig7a_t_settle: float = FIG7A["t_settle"]
    fig7a_window: float = FIG7A["window"]
    fig7a_fresh: tuple = FIG7A["fresh_deg"]
    n_e: int = 50             # Fig. 7b grid
    n_f: int = 50
    chart_speeds: int = 79    # Fig. 7b speed scan, 1..40 m/s (0.5 m/s steps)
    fig2a_record_every: int = 1   # Fig. 2a: plotted every n-th 1 ms step (events are located regardless)
    fig2b_speeds: int = 23        # Fig. 2b: speeds of the bisected boundary, 0.25..3 m/s (0.125 m/s steps)
    fig2b_tol: float = 2e-4       # Fig. 2b: bisection tolerance on d0 [m]
    fig2b_grid_every: int = 2     # Fig. 2b: brute-force check at every n-th boundary speed
    fig2b_grid_d: int = 10        # Fig. 2b: brute-force obstacle sizes (log-spaced)
    cont_steps: int = 2300        # Fig. 7a continued: RK4 steps per period of the shooting map (~0.5 ms)
    cont_ds_max: float = 1.0      # Fig. 7a continued: largest arclength step
    crit_n_e: int = 46            # Fig. 7c criticality chart grid
    crit_n_f: int = 47
    crit_resolution: float = 0.5  # Fig. 7c: speed scan of hopf_points [m/s]


FULL = Grids()
QUICK = Grids(n_k=60, n_v=60, fig7a_dv=4.0, fig7a_t_settle=30.0, fig7a_window=5.0, fig7a_fresh=(1.0, 26.0),
              n_e=10, n_f=10, chart_speeds=14, fig2a_record_every=5, fig2b_speeds=4, fig2b_tol=2e-3,
              fig2b_grid_every=1, fig2b_grid_d=4, cont_steps=1200, cont_ds_max=2.0, crit_n_e=7, crit_n_f=7,
              crit_resolution=2.0)


def grids(quick: bool) -> Grids:
    return QUICK if quick else FULL


def figure(nrows: int = 1, ncols: int = 1, figsize=(7.5, 5.0), **kw):
    """A matplotlib Figure on an Agg canvas and its axes (always 2-d); lazy import, no pyplot, no global backend switch."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "trailer_gym.figures needs matplotlib, an optional dependency: pip install trailer_gym[plots]"
        ) from exc
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def caption(fig, text: str, width: int = 118) -> None:
    """Small grey text under the figure, each line wrapped to ``width`` characters."""
    text = "\n".join(textwrap.fill(line, width, break_on_hyphens=False, subsequent_indent="  ") for line in text.splitlines())
    fig.supxlabel(text, fontsize=7.5, color="0.25", x=0.01, ha="left", multialignment="left")


def save(fig, out_dir: Path | str, name: str) -> Path:
    """Write the PNG (the folder is created if missing) and return its path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / name
    fig.savefig(path, dpi=130)
    return path


def params_text(p, names: Sequence[str]) -> str:
    """"name=value, ..." of the fields ``names`` of a parameter set."""
    def fmt(n):
        value = getattr(p, n)
        if math.isinf(value):
            return f"{n}=inf"
        return f"{n}={value:g}"
    return ", ".join(fmt(n) for n in names)


def trailer_params_text(p: TrailerParams, extra: Sequence[str] = ()) -> str:
    """Every TrailerParams field, grouped with units, for a caption (``extra``: more items after them)."""
    return (f"{params_text(p, ('l', 'b', 'e', 'f', 'h', 'm'))} [m, kg]; {params_text(p, ('k', 'c', 'k1', 'c1'))} "
            f"[N/m, N s/m]; {params_text(p, ('B', 'C', 'D', 'E'))}; {params_text(p, ('theta_x', 'theta_y', 'theta_z'))} "
            f"kg m^2" + "".join(f"; {x}" for x in extra))
