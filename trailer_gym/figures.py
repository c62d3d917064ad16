"""Figures 2, 5-7 of Horvath & Takacs (2020), drawn from trailer_gym's own models, and two beyond it.

    python -m trailer_gym.figures --out docs/figures [--quick] [--only fig2a fig6 fig7a ...] [--ray [ADDRESS]]

Beyond the paper: ``fig7a_cont`` (Fig. 7a with the continued limit-cycle branch, Floquet
stability, folds and lift-off: ``analysis.periodic_orbits``) and ``fig7c`` (the sense of the Hopf
points over (e, f) from the first Lyapunov coefficient: ``analysis.criticality``).

One function per figure; each computes its data with ``trailer_gym.trailer.analysis`` (linear stability),
``trailer_gym.simulate_batch`` (nonlinear trailer simulations) or ``trailer_gym.suitcase`` (the
rigid rocking suitcase of Fig. 2) and returns the path of the PNG it wrote. The brute-force grids
(Figs. 2b, 7a, 7b, 7c) run through ``trailer_gym.trailer.sweeps`` in chunks: in this process by default,
as Ray tasks with ``--ray`` (bit-identical results). ``--quick`` coarsens
every grid (used by the tests); the physics and the scenarios are the same.

The scenarios of the simulated figures are module constants (``FIG2A``, ``FIG2B``, ``FIG6``,
``FIG7A``) so that the README and the tests can quote them. Why these values: see the docstrings
of ``fig2a_suitcase_rocking``, ``fig6_rocking`` and ``fig7a_bifurcation``. matplotlib is an
optional dependency (``pip install trailer_gym[plots]``); it is imported lazily and drawn on an Agg
canvas, so no global backend is changed.
"""

from __future__ import annotations

import argparse
import inspect
import math
import sys
import textwrap
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from trailer_gym.trailer import analysis
from trailer_gym.trailer.params import TrailerParams
from trailer_gym.trailer.simulation import initial_state, simulate
from trailer_gym.suitcase import SuitcaseObstacle, SuitcaseParams, simulate_suitcase
from trailer_gym.suitcase import spatial as suitcase_kernel
from trailer_gym.suitcase.basin import survives
from trailer_gym.trailer.sweeps import (bifurcation_sweeps, criticality_chart, fresh_starts, stability_chart, suitcase_basin,  # noqa: F401
                     suitcase_survival_grid)

PAPER = "Horvath & Takacs 2020"

# Fig. 2a: the default (cabin-case) suitcase over a cylinder under its left wheel, 0.3 m of belt
# ahead. d0 = 45 mm is the largest obstacle the profile allows (1.5 wheel radii, suitcase.basin); it
# is survived up to ~1.2 m/s: at 1.0 m/s the suitcase rocks (6 impacts) and settles, at 1.3 m/s it
# overturns (d0_crit(1.3) ~ 36 mm, so both cases sit well clear of the basin boundary).
FIG2A = dict(d0=0.045, side="left", distance=0.3, survive_speed=1.0, overturn_speed=1.3, t_end=1.5, dt=1e-3)

# Fig. 2b: the basin of the rectilinear motion in (v, d0), the same obstacle placement as Fig. 2a.
FIG2B = dict(v_min=0.25, v_max=3.0, t_end=5.0, d0_min=1e-3)

# Fig. 6: rigid hitch (3 DoF), k = 75 kN/m as in the paper; small c (docs/model.md#reference-values: the dynamic
# instability of eqs. 17-18 is gone for c > ~450 N s/m). c = 0 itself leaves the pitch mode
# undamped: over minutes energy drains into pitch and the rocking dies, so a little damping is used.
FIG6 = dict(k=75000.0, k1=math.inf, c=100.0, speed=15.0, phi0_deg=6.0, t_end=60.0, dt=1e-3)

# Fig. 7a: 4 DoF with the paper's k = 75 kN/m, everything else the Fig. 5 defaults (c = 6000 N s/m).
FIG7A = dict(k=75000.0, v_min=4.0, v_max=48.0, dv=0.5, t_settle=150.0, window=10.0, dt=2e-3,
             seed_deg=0.5, down_start_deg=20.0, fresh_deg=(1.0, 12.0, 24.0, 26.0))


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


# ---------------------------------------------------------------------------------------------
# plotting helpers

def _figure(nrows: int = 1, ncols: int = 1, figsize=(7.5, 5.0), **kw):
    """A matplotlib Figure on an Agg canvas (lazy import; no pyplot, no global backend switch)."""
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


def _caption(fig, text: str, width: int = 118) -> None:
    text = "\n".join(textwrap.fill(line, width, break_on_hyphens=False, subsequent_indent="  ") for line in text.splitlines())
    fig.supxlabel(text, fontsize=7.5, color="0.25", x=0.01, ha="left", multialignment="left")


def _save(fig, out_dir: Path | str, name: str) -> Path:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / name
    fig.savefig(path, dpi=130)
    return path


def _params_text(p: TrailerParams, names: Sequence[str]) -> str:
    def fmt(n):
        value = getattr(p, n)
        if math.isinf(value):
            return f"{n}=inf"
        return f"{n}={value:g}"
    return ", ".join(fmt(n) for n in names)


_GEOMETRY = ("l", "b", "e", "f", "h", "m")
_TYRE = ("B", "C", "D", "E")
_INERTIA = ("theta_x", "theta_y", "theta_z")


def _full_params_text(p: TrailerParams, extra: Sequence[str] = ()) -> str:
    return (f"{_params_text(p, _GEOMETRY)} [m, kg]; {_params_text(p, ('k', 'c', 'k1', 'c1'))} [N/m, N s/m]; "
            f"{_params_text(p, _TYRE)}; {_params_text(p, _INERTIA)} kg m^2" + "".join(f"; {x}" for x in extra))


# ---------------------------------------------------------------------------------------------
# Fig. 2: the rigid rocking suitcase (seed paper §1, docs/suitcase.md)

_SUITCASE_GEOMETRY = ("m", "l", "b", "e", "f", "H", "wheel_radius")
_SUITCASE_INERTIA = ("theta_x", "theta_y", "theta_z")
_SUITCASE_CONTACT = ("restitution", "settle_speed")
_WHEEL_COLORS = {"right": "tab:red", "left": "tab:green"}


def _suitcase_params_text(p: SuitcaseParams, extra: Sequence[str] = ()) -> str:
    return (f"{_params_text(p, _SUITCASE_GEOMETRY)} [kg, m]; {_params_text(p, _SUITCASE_INERTIA)} kg m^2; "
            f"{_params_text(p, _SUITCASE_CONTACT)} [1, m/s]" + "".join(f"; {x}" for x in extra))


def fig2_params() -> SuitcaseParams:
    """The default SuitcaseParams: the documented cabin-size case (the seed paper's is unpublished)."""
    return SuitcaseParams()


def fig2a_obstacle() -> SuitcaseObstacle:
    return SuitcaseObstacle(FIG2A["d0"], FIG2A["side"], FIG2A["distance"])


def fig2a_run(speed: float, record_every: int = 1):
    """The Fig. 2a crossing at ``speed``: a SuitcaseResult."""
    return simulate_suitcase(fig2_params(), FIG2A["t_end"], speed=speed, obstacle=fig2a_obstacle(), dt=FIG2A["dt"],
                             record_every=record_every)


def _road_under_wheels(res, p: SuitcaseParams, obstacle: SuitcaseObstacle) -> np.ndarray:
    """Height of the road surface (the obstacle's profile) under each wheel [m], columns (right, left)."""
    obst = obstacle.to_array(p)
    points = (np.array([-p.l, -p.b, 0.0]), np.array([-p.l, p.b, 0.0]))
    out = np.zeros((len(res.t), 2))
    for i, y in enumerate(res.state):
        R = np.array(suitcase_kernel.rotation(y[0:4])).reshape(3, 3)
        for k, pk in enumerate(points):
            out[i, k] = suitcase_kernel.profile(float(y[7] + (R @ pk)[0]), k, obst)[0]
    return out


def _suitcase_column(axes, res, road: np.ndarray, static: float, t_end: float) -> None:
    ax_h, ax_phi, ax_n = axes
    t = res.t
    ax_h.fill_between(t, 0.0, road[:, 1] * 1e3, color="0.8", lw=0, label="obstacle under the left wheel")
    for k, name in enumerate(("right", "left")):
        ax_h.plot(t, (res.wheel_heights[:, k] + road[:, k]) * 1e3, color=_WHEEL_COLORS[name], lw=1.1,
                  label=f"{name} wheel")
        ax_n.plot(t, res.normal_forces[:, k], color=_WHEEL_COLORS[name], lw=1.0,
                  label=f"{name} wheel $N_{name[0].upper()}$")
    ax_n.axhline(static, color="0.4", lw=0.8, ls=":", label=f"static {static:.1f} N")
    ax_phi.plot(t, np.degrees(res.phi), color="tab:blue", lw=1.1)
    ax_phi.axhline(0.0, color="k", lw=0.6)
    for ev in res.events:
        if ev.kind in ("impact", "lift-off"):
            for ax in axes:
                ax.axvline(ev.time, color=_WHEEL_COLORS[ev.wheel], lw=0.6, alpha=0.3, zorder=0)
            ax_h.plot([ev.time], [1.0], transform=ax_h.get_xaxis_transform(), clip_on=False, ls="none", ms=6,
                      marker="v" if ev.kind == "impact" else "^", color=_WHEEL_COLORS[ev.wheel], zorder=5)
    if res.overturned:
        for ax in axes:
            ax.axvline(res.status_time, color="k", lw=1.0, ls="--")
        ax_phi.annotate(f"overturn: CoM past the plane\nthrough A and the support wheel\nt = {res.status_time:.2f} s",
                        (res.status_time, 0.5), xycoords=("data", "axes fraction"), xytext=(-4, 0),
                        textcoords="offset points", ha="right", va="center", fontsize=7.5)
    ax_h.set_ylabel("wheel height above\nthe flat road [mm]")
    ax_phi.set_ylabel("roll $\\varphi$ [deg]\n(> 0: left wheel up)")
    ax_n.set_ylabel("normal force [N]")
    ax_n.set_xlabel("time t [s]")
    ax_n.set_xlim(0.0, t_end)
    for ax in axes:
        ax.grid(alpha=0.3, lw=0.5)


def fig2a_suitcase_rocking(out_dir: Path | str, quick: bool = False) -> Path:
    """Time histories of the rigid suitcase crossing a cylinder under its left wheel (seed Fig. 2a).

    Scenario (``FIG2A``): the default SuitcaseParams, d0 = 45 mm (the largest the obstacle profile
    allows, 1.5 wheel radii) 0.3 m ahead of the left wheel. At 1.0 m/s the left wheel climbs the
    cylinder and is thrown off it, the suitcase rocks onto the right wheel and back (6 impacts, max
    roll ~21 deg) and is back on both wheels after ~0.9 s; the 45 mm obstacle is survived up to
    ~1.2 m/s. At 1.3 m/s (basin boundary d0_crit ~ 36 mm there) the left wheel leaves the obstacle
    airborne, the right wheel lands, and the suitcase tips over it.
    """
    g = QUICK if quick else FULL
    p = fig2_params()
    obstacle = fig2a_obstacle()
    cases = [(v, fig2a_run(v, g.fig2a_record_every)) for v in (FIG2A["survive_speed"], FIG2A["overturn_speed"])]
    static = float(cases[0][1].normal_forces[0, 0])

    fig, axes = _figure(3, 2, figsize=(9.5, 7.6), sharex="col", height_ratios=(1.2, 1.0, 1.0))
    for col, (v, res) in enumerate(cases):
        road = _road_under_wheels(res, p, obstacle)
        end = FIG2A["t_end"] if res.status == "ok" else min(FIG2A["t_end"], res.status_time + 0.1)
        _suitcase_column(axes[:, col], res, road, static, end)
        kinds = [e.kind for e in res.events]
        settled = np.nonzero(res.mode != suitcase_kernel.BOTH)[0]
        outcome = (f"settles on both wheels at {res.t[min(settled[-1] + 1, len(res.t) - 1)]:.2f} s"
                   if res.status == "ok" and settled.size else res.status)
        n_imp, n_lift = kinds.count("impact"), kinds.count("lift-off")
        axes[0, col].set_title(f"v = {v:g} m/s, d0 = {FIG2A['d0'] * 1e3:g} mm: {n_imp} impact{'s' * (n_imp != 1)}, "
                               f"{n_lift} lift-off{'s' * (n_lift != 1)}, {outcome}\nmax |roll| "
                               f"{np.degrees(np.abs(res.phi).max()):.1f} deg", fontsize=8.5)
    from matplotlib.lines import Line2D

    handles, _ = axes[0, 0].get_legend_handles_labels()
    handles += [Line2D([], [], ls="none", marker="v", color="0.3", label="impact (colour: wheel)"),
                Line2D([], [], ls="none", marker="^", color="0.3", label="lift-off")]
    axes[0, 0].legend(handles=handles, fontsize=7, loc="upper right")
    axes[2, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle(f"Rigid two-wheeled suitcase over a cylinder under the left wheel (cf. {PAPER}, Fig. 2a)",
                 fontsize=10)
    _caption(fig, f"trailer_gym.suitcase.simulate_suitcase: non-smooth, non-holonomic rigid model (point contacts, "
                  f"no lateral slip, inelastic impacts e_n = {p.restitution:g}), RK4 dt = {FIG2A['dt'] * 1e3:g} ms "
                  f"with events located inside the step. Cylinder axis {FIG2A['distance']:g} m of belt ahead of the left "
                  f"wheel; grey: the profile a {p.wheel_radius * 2e3:g} mm wheel traces over it. Markers and faint "
                  f"lines: located impacts and lift-offs. The paper's Fig. 2a shows measured marker trajectories of a real "
                  f"suitcase on a conveyor belt; this is the model's picture for the default SuitcaseParams, a "
                  f"documented plausible cabin case, not the paper's (unpublished) one.\n" + _suitcase_params_text(p),
             width=150)
    return _save(fig, out_dir, "fig2a_suitcase_rocking.png")


def _knee_speed(p: SuitcaseParams, d0: float, v_lo: float, v_hi: float, tol: float, **kw) -> float:
    """The speed in [v_lo, v_hi] where the obstacle d0 stops being survived (bisection; v_lo survives)."""
    while v_hi - v_lo > tol:
        mid = 0.5 * (v_lo + v_hi)
        v_lo, v_hi = (mid, v_hi) if survives(p, mid, d0, **kw) else (v_lo, mid)
    return v_lo


def fig2b_suitcase_basin(out_dir: Path | str, quick: bool = False, executor=None) -> Path:
    """Basin of attraction of the rectilinear motion in the (v, d0) plane (seed Fig. 2b).

    The boundary is ``suitcase.basin_boundary`` (bisection on d0 at each speed), validated by a
    brute-force grid of runs at every ``fig2b_grid_every``-th boundary speed.
    """
    g = QUICK if quick else FULL
    p = fig2_params()
    cap = 1.5 * p.wheel_radius
    kw = dict(t_end=FIG2B["t_end"], side=FIG2A["side"], distance=FIG2A["distance"])
    speeds = np.linspace(FIG2B["v_min"], FIG2B["v_max"], g.fig2b_speeds)
    crit = suitcase_basin(p, speeds, tol=g.fig2b_tol, executor=executor, **kw)
    grid_v = speeds[::g.fig2b_grid_every]
    grid_crit = crit[::g.fig2b_grid_every]
    grid_d = np.geomspace(FIG2B["d0_min"], cap, g.fig2b_grid_d)
    alive = suitcase_survival_grid(p, grid_v, grid_d, executor=executor, **kw)
    # a grid point contradicts the boundary if it survived above d0_crit + tol or overturned at or below d0_crit
    d, dc = grid_d[None, :], grid_crit[:, None]
    wrong = (alive & (d > dc + g.fig2b_tol)) | (~alive & (d <= dc))
    # where the largest obstacle stops being survived: the knee of the boundary
    full = np.nonzero(crit >= cap)[0]
    curve_v, curve_d = list(speeds), list(crit)
    knee = None
    if full.size and full[-1] + 1 < len(speeds):
        i = int(full[-1])
        knee = _knee_speed(p, cap, float(speeds[i]), float(speeds[i + 1]), (speeds[1] - speeds[0]) / 64, **kw)
        curve_v.insert(i + 1, knee)
        curve_d.insert(i + 1, cap)
    curve_v, curve_d = np.array(curve_v), np.array(curve_d)
    tail = (speeds >= 1.5) & (crit > 0)
    slope = np.polyfit(np.log(speeds[tail]), np.log(crit[tail]), 1)[0] if tail.sum() >= 3 else None

    fig, axes = _figure(figsize=(9.5, 5.4))
    ax = axes[0, 0]
    y_lo, y_hi = 0.5, cap * 1e3 * 1.35
    shown = np.clip(curve_d * 1e3, y_lo, None)
    ax.fill_between(curve_v, y_lo, shown, color="#4caf50", alpha=0.18, lw=0,
                    label="survives (rectilinear motion regained)")
    ax.fill_between(curve_v, shown, cap * 1e3, color="#e53935", alpha=0.14, lw=0, label="overturns")
    ax.axhspan(cap * 1e3, y_hi, facecolor="none", edgecolor="0.6", hatch="///", lw=0)
    ax.axhline(cap * 1e3, color="0.4", lw=0.8)
    ax.text(FIG2B["v_max"], math.sqrt(cap * 1e3 * y_hi), f"d0 cap 1.5 r_w = {cap * 1e3:g} mm (not simulated above) ",
            ha="right", va="center", fontsize=7.5, color="0.25", bbox=dict(facecolor="w", edgecolor="none", pad=1.0))
    ax.plot(curve_v, shown, color="k", lw=1.5, label=f"boundary d0_crit(v): bisection, tol {g.fig2b_tol * 1e3:g} mm")
    ax.plot(speeds, np.clip(crit * 1e3, y_lo, None), ls="none", marker="o", ms=3.5, color="k")
    ax.scatter(np.repeat(grid_v, len(grid_d))[alive.ravel()], np.tile(grid_d, len(grid_v))[alive.ravel()] * 1e3,
               s=16, color="#2e7d32", zorder=4, label="brute force: survived")
    ax.scatter(np.repeat(grid_v, len(grid_d))[~alive.ravel()], np.tile(grid_d, len(grid_v))[~alive.ravel()] * 1e3,
               s=16, color="#c62828", marker="x", zorder=4, label="brute force: overturned")
    for v, marker, name in ((FIG2A["survive_speed"], "*", "Fig. 2a: survives"),
                            (FIG2A["overturn_speed"], "X", "Fig. 2a: overturns")):
        ax.plot([v], [FIG2A["d0"] * 1e3], marker=marker, ms=11, color="w", mec="k", ls="none", zorder=5, label=name)
    ax.set_yscale("log")
    ax.set_ylim(y_lo, y_hi)
    ticks = [t for t in (0.5, 1, 2, 5, 10, 20) if t < cap * 1e3] + [cap * 1e3]
    ax.set_yticks(ticks, [f"{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.set_xlim(FIG2B["v_min"] - 0.05, FIG2B["v_max"] + 0.05)
    ax.set_xlabel("towing (belt) speed v [m/s]")
    ax.set_ylabel("obstacle diameter d0 [mm]")
    ax.grid(alpha=0.3, lw=0.5, which="both")
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_title(f"Rigid suitcase: basin of attraction of the rectilinear motion (cf. {PAPER}, Fig. 2b)", fontsize=9.5)
    knee_text = f"; the {cap * 1e3:g} mm cap is survived up to v = {knee:.3f} m/s" if knee is not None else ""
    slope_text = f"; for v >= 1.5 m/s d0_crit ~ v^{slope:.1f}" if slope is not None else ""
    _caption(fig, f"Obstacle under the left wheel, {FIG2A['distance']:g} m ahead; a run survives if it does not "
                  f"overturn within {FIG2B['t_end']:g} s. {len(speeds)} bisected speeds{knee_text}{slope_text}. Brute force: "
                  f"{alive.size} runs on {len(grid_v)} speeds x {len(grid_d)} log-spaced d0, {int(wrong.sum())} "
                  f"disagree with the boundary. d0 is capped at 1.5 wheel radii: the profile's entry slope "
                  f"2 sqrt(r_w r0)/(r_w - r0) grows without bound towards 2 r_w (6.9 at the cap). The paper's Fig. 2b "
                  f"is measured on a real suitcase (parameters unpublished); the default SuitcaseParams is a "
                  f"documented plausible cabin case, so only the trend (the basin shrinks with v) compares, not the numbers.\n"
                  + _suitcase_params_text(p), width=150)
    return _save(fig, out_dir, "fig2b_suitcase_basin.png")


# ---------------------------------------------------------------------------------------------
# Fig. 5a

def _rightmost_real(p: TrailerParams, v: float, coords=None) -> float:
    return analysis.rightmost_root(p, v, coords).real


def _largest_real_root(p: TrailerParams, v: float, coords=None) -> float:
    """Largest purely real characteristic root (the divergence root; -inf if there is none)."""
    roots = analysis.characteristic_roots(p, v, coords)
    scale = 1e-9 * max(1.0, float(np.abs(roots).max()))
    real = roots.real[np.abs(roots.imag) <= scale]
    return float(real.max()) if real.size else -math.inf


def fig5a_stiffness(out_dir: Path | str, quick: bool = False, v: float = 20.0) -> Path:
    """Re of the rightmost root vs suspension stiffness k, rigid hitch (3 DoF), v = 20 m/s (Fig. 5a).

    The c = 0 curve is the setting of eqs. (17)-(18) and uses the yaw-roll subsystem (psi, phi):
    at c = 0 the decoupled pitch root sits on Re = 0 and would mask the lateral curve. The
    c = 6000 N s/m curve (Fig. 5 value) uses all three coordinates (psi, theta, phi).
    """
    g = QUICK if quick else FULL
    base = TrailerParams().replace(k1=math.inf)
    k_cr, k_cr1, k_cr2 = analysis.critical_stiffnesses(base)
    ks = np.geomspace(1e3, 2e5, g.n_k)
    ks = np.unique(np.concatenate([ks, [k_cr1 * 0.999, k_cr1 * 1.001, k_cr2 * 0.999, k_cr2 * 1.001]]))
    lateral = ("psi", "phi")
    re0 = np.array([_rightmost_real(base.replace(k=k, c=0.0), v, lateral) for k in ks])
    real0 = np.array([_largest_real_root(base.replace(k=k, c=0.0), v, lateral) for k in ks])
    re6 = np.array([_rightmost_real(base.replace(k=k, c=6000.0), v) for k in ks])

    fig, axes = _figure(2, 1, figsize=(7.5, 6.8), sharex=True, height_ratios=(1.0, 1.3))
    for ax, zoom in zip(axes[:, 0], (False, True)):
        ax.axhline(0.0, color="k", lw=0.8)
        ax.axvspan(k_cr1, k_cr2, color="tab:red", alpha=0.08, lw=0)
        ax.plot(ks, re0, color="tab:red", lw=1.8, label="c = 0, yaw-roll subsystem (psi, phi): rightmost root")
        if zoom:
            ax.plot(ks, np.where(np.isfinite(real0), real0, np.nan), color="k", lw=1.2, ls=":", zorder=4,
                    label="c = 0: largest real (divergence) root")
        ax.plot(ks, re6, color="tab:blue", lw=1.5, ls="--", label="c = 6000 N s/m, all of (psi, theta, phi)")
        for kk, name, style in ((k_cr, "k_cr eq.(14)", ":"), (k_cr1, "k_cr1 eq.(17)", "-"), (k_cr2, "k_cr2 eq.(18)", "-")):
            ax.axvline(kk, color="0.3", lw=1.0, ls=style)
        ax.set_xscale("log")
        ax.set_ylabel("Re $\\lambda_{max}$ [1/s]")
        ax.grid(alpha=0.3, which="both", lw=0.5)
    top, bottom = axes[0, 0], axes[1, 0]
    bottom.set_ylim(-0.12, 0.12)
    for kk, name in ((k_cr, f"k_cr = {k_cr:.0f}\n(pitch, eq. 14)"), (k_cr1, f"k_cr1 = {k_cr1:.0f}\n(eq. 17)"),
                     (k_cr2, f"k_cr2 = {k_cr2:.0f}\n(eq. 18)")):
        top.annotate(name + " N/m", (kk, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -3),
                     textcoords="offset points", va="top", fontsize=7.5)
    bottom.text(math.sqrt(k_cr1 * k_cr2), 0.1, "dynamic instability\n(growing rocking/snaking)", ha="center",
                va="top", fontsize=8, color="tab:red")
    bottom.text(0.5 * (1e3 * 1.2 + k_cr1) / 2, -0.1, "static\n(falls over)", ha="center", va="bottom", fontsize=8,
                color="tab:red")
    bottom.set_xlabel("suspension stiffness k [N/m]")
    top.set_title(f"Rigid hitch (3 DoF), v = {v:g} m/s: rightmost characteristic root (cf. {PAPER}, Fig. 5a)",
                  fontsize=9.5)
    bottom.set_title("zoom near Re = 0", fontsize=8.5)
    bottom.legend(fontsize=7.5, loc="lower right")
    _caption(fig, "Vertical lines: closed forms (14), (17), (18) (analysis.critical_stiffnesses); k1 = inf. "
                  "At k_cr1 a real root leaves the right half-plane while a complex pair is already unstable, so the "
                  "max-Re curve does not cross zero there (dotted: the real root does). Pitch (theta) is left out of the "
                  "c = 0 curve: undamped, its roots sit on Re = 0.\n" + _full_params_text(base.replace(c=0.0)))
    return _save(fig, out_dir, "fig5a_stiffness.png")


# ---------------------------------------------------------------------------------------------
# Fig. 5b

def fig5b_speed(out_dir: Path | str, quick: bool = False) -> Path:
    """Re of the rightmost root vs towing speed v, default 4-DoF model (Fig. 5b)."""
    g = QUICK if quick else FULL
    p = TrailerParams()
    vs = np.linspace(1.0, 40.0, g.n_v)
    re = np.array([_rightmost_real(p, v) for v in vs])
    windows = analysis.unstable_speed_range(p, 1.0, 40.0)

    fig, axes = _figure(figsize=(7.5, 4.8))
    ax = axes[0, 0]
    ax.axhline(0.0, color="k", lw=0.8)
    for lo, hi in windows:
        ax.axvspan(lo, hi, color="tab:red", alpha=0.12, lw=0, label=f"linearly unstable: {lo:.2f} - {hi:.2f} m/s")
        for edge in (lo, hi):
            ax.axvline(edge, color="tab:red", lw=0.8, ls="--")
            ax.annotate(f"{edge:.1f} m/s", (edge, 0.97), xycoords=("data", "axes fraction"), xytext=(3, 0),
                        textcoords="offset points", fontsize=8, color="tab:red", va="top")
    ax.plot(vs, re, color="tab:blue", lw=1.8, label="rightmost root, 4 DoF (psi, theta, phi, u)")
    ax.set_xlabel("towing speed v [m/s]")
    ax.set_ylabel("Re $\\lambda_{max}$ [1/s]")
    ax.set_ylim(max(-1.5, float(re.min()) - 0.05), max(0.1, float(re.max()) + 0.05))
    ax.set_xlim(vs[0], vs[-1])
    ax.grid(alpha=0.3, lw=0.5)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f"4-DoF trailer, flexible hitch: unstable speed range (cf. {PAPER}, Fig. 5b)", fontsize=9.5)
    _caption(fig, "Window from analysis.unstable_speed_range (sign changes of max Re, refined by Brent's method). "
                  "theta_x, theta_z calibrated so that the window is 10-26 m/s as read off the paper (docs/model.md#inertia-calibration).\n"
                  + _full_params_text(p))
    return _save(fig, out_dir, "fig5b_speed.png")


# ---------------------------------------------------------------------------------------------
# Fig. 6

def fig6_params() -> TrailerParams:
    return TrailerParams().replace(k=FIG6["k"], k1=FIG6["k1"], c=FIG6["c"])


def fig6_rocking(out_dir: Path | str, quick: bool = False) -> Path:
    """Time histories of psi, theta, phi and the wheel loads: rigid hitch, k = 75 kN/m (Fig. 6).

    Scenario (``FIG6``): c = 100 N s/m, v = 15 m/s, initial roll 6 deg at rest (below the ~9.4 deg
    at which a wheel unloads statically). With c = 6000 the rectilinear motion is stable at
    k = 75 kN/m; for c below ~450 N s/m the complex pair of eqs. (17)-(18) is unstable (growth
    ~0.035 1/s here), the roll oscillation grows, the wheels start to lift off alternately after
    ~25 s and the motion settles by ~50 s on a rocking cycle of ~17 deg that persists (checked to
    300 s) without rolling over. Exact c = 0 grows too, but its undamped pitch mode soaks up the
    energy over minutes and the rocking then dies out, so it is not a clean picture of Fig. 6.
    """
    p = fig6_params()
    v = FIG6["speed"]
    res = simulate(p, FIG6["t_end"], dt=FIG6["dt"], x0=initial_state(v, phi=math.radians(FIG6["phi0_deg"])), speed=v)
    lam = analysis.rightmost_root(p, v)
    static = p.static_wheel_load
    lifted = res.wheel_loads < 0.01 * static
    first = res.t[np.argmax(lifted.any(axis=1))] if lifted.any() else None

    fig, axes = _figure(4, 1, figsize=(7.5, 8.0), sharex=True)
    names = (("psi", 0, "yaw $\\psi$ [deg]"), ("theta", 1, "pitch $\\vartheta$ [deg]"), ("phi", 2, "roll $\\varphi$ [deg]"))
    for ax, (_, i, label) in zip(axes[:3, 0], names):
        ax.plot(res.t, np.degrees(res.q[:, i]), lw=0.8, color="tab:blue")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, lw=0.5)
    ax = axes[3, 0]
    ax.plot(res.t, res.wheel_loads[:, 0] / 1e3, lw=0.8, color="tab:red", label="right wheel $F_R$")
    ax.plot(res.t, res.wheel_loads[:, 1] / 1e3, lw=0.8, color="tab:green", label="left wheel $F_L$", alpha=0.85)
    ax.axhline(static / 1e3, color="0.4", lw=0.8, ls=":", label=f"static load {static / 1e3:.2f} kN")
    ax.set_ylabel("wheel load [kN]")
    ax.set_xlabel("time t [s]")
    ax.set_xlim(0, res.t[-1])
    ax.grid(alpha=0.3, lw=0.5)
    ax.legend(fontsize=7.5, loc="upper left", ncol=3)
    axes[0, 0].set_title(f"Rigid hitch, k = {p.k:g} N/m: growth to large-amplitude rocking (cf. {PAPER}, Fig. 6)",
                         fontsize=9.5)
    tail = res.t > res.t[-1] - 10.0
    extra = [f"v = {v:g} m/s, initial roll {FIG6['phi0_deg']:g} deg (all rates 0), RK4 dt = {FIG6['dt'] * 1e3:g} ms, "
             f"status: {res.status}",
             f"linear: rightmost root {lam.real:+.3f} {lam.imag:+.2f}i 1/s; first lift-off at "
             f"{'-' if first is None else f'{first:.1f} s'}; last 10 s: max|phi| = "
             f"{np.degrees(np.abs(res.q[tail, 2]).max()):.1f} deg"]
    _caption(fig, "c well below ~450 N s/m (above it the 3-DoF rectilinear motion is stable at k = 75 kN/m, docs/model.md#reference-values); "
                  "the wheels lift off alternately (load = 0) once the roll amplitude passes ~(L0-h)/b.\n"
                  + _full_params_text(p, extra[:1]) + "\n" + extra[1])
    return _save(fig, out_dir, "fig6_rocking.png")


# ---------------------------------------------------------------------------------------------
# Fig. 7a

def fig7a_params() -> TrailerParams:
    return TrailerParams().replace(k=FIG7A["k"])


def fig7a_bifurcation(out_dir: Path | str, quick: bool = False, executor=None) -> Path:
    """Brute-force bifurcation diagram of the 4-DoF model, k = 75 kN/m (Fig. 7a).

    With the default c = 6000 N s/m and the calibrated inertias, k = 75 kN/m has a linear
    instability window of about 7.7-44.3 m/s, so the diagram is not trivial. Speeds 4..48 m/s
    (``FIG7A``) cover both Hopf points. Top: steady roll amplitude of the up- and down-sweeps and of
    fresh starts from several initial roll angles; roll-overs are marked. Bottom: Re of the
    rightmost root.

    What it shows (full grid): the amplitude grows continuously from 0 at both Hopf points (slow
    transients, no coexisting large cycle outside the window: both look supercritical here, not
    the subcritical Hopf the paper suspects); inside, a lift-off rocking branch (12-20 deg) and a
    snaking branch without lift-off (5-8 deg) coexist for about 34.8-36 m/s (the up- and
    down-sweeps jump at different speeds; checked with dt = 1 ms over 300 s). Fresh starts from
    26 deg roll over below ~38 m/s (static tipping), those from <= 24 deg never do.
    """
    g = QUICK if quick else FULL
    p = fig7a_params()
    speeds = np.arange(FIG7A["v_min"], FIG7A["v_max"] + 1e-9, g.fig7a_dv)
    dt = FIG7A["dt"]
    sweeps = bifurcation_sweeps(p, speeds, g.fig7a_t_settle, g.fig7a_window, dt, FIG7A["seed_deg"],
                                FIG7A["down_start_deg"], executor=executor)
    fresh = fresh_starts(p, speeds, g.fig7a_fresh, g.fig7a_t_settle, g.fig7a_window, dt, executor=executor)
    vs = np.linspace(FIG7A["v_min"], FIG7A["v_max"], g.n_v)
    re = np.array([_rightmost_real(p, v) for v in vs])
    windows = analysis.unstable_speed_range(p, FIG7A["v_min"], FIG7A["v_max"])
    lift_angle = math.degrees((p.free_length - p.h) / p.b)

    fig, axes = _figure(2, 1, figsize=(7.5, 7.2), sharex=True, height_ratios=(2.2, 1.0))
    top, bottom = axes[0, 0], axes[1, 0]
    for ax in (top, bottom):
        for lo, hi in windows:
            ax.axvspan(lo, hi, color="tab:red", alpha=0.08, lw=0)
        ax.grid(alpha=0.3, lw=0.5)
    fv = np.array([r[0] for r in fresh])
    fa = np.array([r[3] for r in fresh])
    ok = np.array([r[2] == "ok" for r in fresh])
    top.scatter(fv[ok], fa[ok], s=14, color="0.55", zorder=2, label="fresh starts from rest, roll "
                + ", ".join(f"{a:g}" for a in g.fig7a_fresh) + " deg")
    rolled = [(r[0], r[1]) for r in fresh if r[2] == "rolled_over"]
    other = [(r[0], r[1], r[2]) for r in fresh if r[2] not in ("ok", "rolled_over")]
    if rolled:
        rv, ra = np.array(rolled).T
        top.scatter(rv, ra, marker="x", s=30, color="tab:red", zorder=3,
                    label="rolled over (plotted at its initial roll)")
    if other:
        ov, oa = np.array([o[:2] for o in other]).T
        top.scatter(ov, oa, marker="+", s=30, color="k", zorder=3, label="other failure (" +
                    ", ".join(sorted({o[2] for o in other})) + ")")
    for name, color, marker, shift in (("up", "tab:blue", "^", -0.12), ("down", "tab:orange", "v", 0.12)):
        o = sweeps[name]
        top.plot(speeds + shift, o["amp"], color=color, lw=1.0, alpha=0.8, zorder=3)
        lift = o["lift"]
        top.scatter(speeds[lift] + shift, o["amp"][lift], marker=marker, s=30, color=color, zorder=4,
                    label=f"sweep {name}: wheel lift-off (filled)")
        top.scatter(speeds[~lift] + shift, o["amp"][~lift], marker=marker, s=30, facecolors="white",
                    edgecolors=color, zorder=4, label=f"sweep {name}: both wheels on the ground (open)")
        bad = [i for i, s in enumerate(o["status"]) if s != "ok"]
        if bad:
            top.scatter(speeds[bad] + shift, np.zeros(len(bad)), marker="x", s=40, color=color, zorder=5,
                        label=f"sweep {name}: rolled over (restarted)")
    top.axhline(lift_angle, color="0.3", lw=0.8, ls=":")
    top.annotate(f"static lift-off angle (L0-h)/b = {lift_angle:.1f} deg", (speeds[-1], lift_angle),
                 xytext=(0, 2), textcoords="offset points", fontsize=7.5, color="0.3", ha="right")
    top.set_ylabel("steady roll amplitude max|$\\varphi$| [deg]")
    top.set_ylim(-1.0, max(g.fig7a_fresh) + 10.0)
    top.legend(fontsize=6.5, loc="upper center", ncol=2, framealpha=0.9)
    top.set_title(f"4 DoF, k = {p.k:g} N/m: brute-force bifurcation diagram (cf. {PAPER}, Fig. 7a)", fontsize=9.5)
    bottom.axhline(0.0, color="k", lw=0.8)
    bottom.plot(vs, re, color="tab:blue", lw=1.6)
    for lo, hi in windows:
        for edge in (lo, hi):
            if FIG7A["v_min"] < edge < FIG7A["v_max"]:
                bottom.axvline(edge, color="tab:red", lw=0.8, ls="--")
                bottom.annotate(f"{edge:.1f}", (edge, 0.03), xycoords=("data", "axes fraction"), xytext=(3, 0),
                                textcoords="offset points", fontsize=8, color="tab:red")
    bottom.set_ylabel("Re $\\lambda_{max}$ [1/s]")
    bottom.set_xlabel("towing speed v [m/s]")
    bottom.set_xlim(speeds[0] - 1, speeds[-1] + 1)
    _caption(fig, f"Each speed: {g.fig7a_t_settle:g} s of RK4 (dt = {dt * 1e3:g} ms), amplitude over the last "
                  f"{g.fig7a_window:g} s. Sweeps: continuation from the previous speed's final state, re-seeded "
                  f"with a {FIG7A['seed_deg']:g} deg roll kick where it had settled; the down-sweep starts from "
                  f"{FIG7A['down_start_deg']:g} deg roll. Shaded: linearly unstable. Markers offset +-0.12 m/s. Near "
                  f"the Hopf points growth and decay rates tend to 0, so the transients outlast the settling time and "
                  f"the points there scatter.\n"
                  + _full_params_text(p))
    return _save(fig, out_dir, "fig7a_bifurcation.png")


# ---------------------------------------------------------------------------------------------
# Fig. 7b

def fig7b_ef_chart(out_dir: Path | str, quick: bool = False, executor=None) -> Path:
    """(e, f) chart: green where the rectilinear motion is linearly stable at every v in 1..40 m/s (Fig. 7b)."""
    g = QUICK if quick else FULL
    p = TrailerParams()
    es = np.linspace(-0.5, 2.5, g.n_e)
    fs = np.linspace(-0.3, 2.0, g.n_f)
    speeds = np.linspace(1.0, 40.0, g.chart_speeds)
    worst = stability_chart(p, es, fs, speeds, executor=executor)
    unstable = worst > 0.0

    from matplotlib.colors import ListedColormap

    fig, axes = _figure(figsize=(7.0, 5.8))
    ax = axes[0, 0]
    de, df = es[1] - es[0], fs[1] - fs[0]
    ax.imshow(unstable.astype(float), origin="lower", aspect="auto", cmap=ListedColormap(["#4caf50", "#e53935"]),
              vmin=0, vmax=1, extent=(es[0] - de / 2, es[-1] + de / 2, fs[0] - df / 2, fs[-1] + df / 2))
    if 0 < unstable.sum() < unstable.size and min(len(es), len(fs)) >= 3:
        ax.contour(es, fs, worst, levels=[0.0], colors="k", linewidths=0.8)
    ax.plot([p.e], [p.f], marker="*", ms=12, color="w", mec="k", label=f"Fig. 5 default (e, f) = ({p.e:g}, {p.f:g}) m")
    ax.set_xlabel("e: centre of mass ahead of the axle [m]")
    ax.set_ylabel("f: centre of mass above the hitch / roll axis [m]")
    from matplotlib.patches import Patch

    handles = [Patch(color="#4caf50", label="stable for all v in 1-40 m/s"),
               Patch(color="#e53935", label="unstable for some v in 1-40 m/s")]
    handles += ax.get_legend_handles_labels()[0]
    ax.legend(handles=handles, fontsize=8, loc="upper left", framealpha=0.9)
    ax.set_title(f"Linear stability of the rectilinear motion over (e, f), 4 DoF (cf. {PAPER}, Fig. 7b)", fontsize=9.5)
    frac = unstable.mean()
    _caption(fig, f"Grid {len(es)} x {len(fs)}; at each point max Re of the rightmost root over {len(speeds)} speeds "
                  f"1-40 m/s (unstable: > 0; a window narrower than {speeds[1] - speeds[0]:.2f} m/s can be missed). "
                  f"Black line: max Re = 0. Unstable fraction of the chart: {frac:.0%}. Inertias held at their defaults; the "
                  f"default (e, f) lies in the unstable set (its 10-26 m/s window, Fig. 5b).\n"
                  + _full_params_text(p))
    return _save(fig, out_dir, "fig7b_ef_chart.png")


# ---------------------------------------------------------------------------------------------

# ---------------------------------------------------------------------------------------------
# Beyond the paper: continued limit cycles over Fig. 7a, and the criticality of the Hopf points

# Fig. 7c: the (e, f) plane of Fig. 7b at the Fig. 5 defaults; Hopf points searched over 1-60 m/s.
FIG7C = dict(e_min=-0.5, e_max=2.5, f_min=-0.3, f_max=2.0, v_min=1.0, v_max=60.0, liftoff_dv=1.0)


def continued_branches(p: TrailerParams, g: Grids = FULL) -> list:
    """The limit-cycle branches of ``p`` from its Hopf points in Fig. 7a's speed range.

    The branch from the lowest Hopf point is followed past wheel lift-off towards the highest one;
    if it does not get there, the branch of the highest Hopf point is added (down to lift-off).
    """
    hps = analysis.hopf_points(p, FIG7A["v_min"], FIG7A["v_max"])
    if not hps:
        return []
    lo, hi = hps[0], hps[-1]
    first = analysis.periodic_orbits(p, lo.v, hi.v, stop_at_liftoff=False, steps_per_period=g.cont_steps,
                                     ds_max=g.cont_ds_max, max_steps=300, max_roll_deg=40.0)
    branches = [first]
    if len(hps) > 1 and not first.stop_reason.startswith("reached the Hopf"):
        branches.append(analysis.periodic_orbits(p, hi.v, lo.v, ds_max=g.cont_ds_max, max_steps=150))
    return branches


def _branch_lines(ax, branch, color: str, label: str) -> None:
    v, a, st = branch.v, branch.roll_amplitude_deg, branch.stable
    start, labelled = 0, set()
    for i in range(1, len(v) + 1):
        if i == len(v) or st[i] != st[start]:
            seg = slice(start, min(i + 1, len(v)))
            kind = "stable" if st[start] else "unstable"
            ax.plot(v[seg], a[seg], color=color, lw=1.8, ls="-" if st[start] else "--", zorder=6,
                    label=None if kind in labelled else f"{label}: {kind} cycles")
            labelled.add(kind)
            start = i


def fig7a_continuation(out_dir: Path | str, quick: bool = False, executor=None) -> Path:
    """Fig. 7a redrawn: the continued limit-cycle branch (``analysis.periodic_orbits``) over the brute force.

    Stable cycles solid, unstable dashed (Floquet multipliers); Hopf points with their first
    Lyapunov coefficient; folds of cycles, branch points and the first wheel lift-off marked. Brute
    force: the sweeps and fresh starts of ``fig7a_bifurcation`` (same settings). Bottom: the largest
    non-trivial Floquet multiplier modulus along the branch.
    """
    g = QUICK if quick else FULL
    p = fig7a_params()
    speeds = np.arange(FIG7A["v_min"], FIG7A["v_max"] + 1e-9, g.fig7a_dv)
    dt = FIG7A["dt"]
    t0 = time.perf_counter()
    branches = continued_branches(p, g)
    t_cont = time.perf_counter() - t0
    sweeps = bifurcation_sweeps(p, speeds, g.fig7a_t_settle, g.fig7a_window, dt, FIG7A["seed_deg"],
                                FIG7A["down_start_deg"], executor=executor)
    fresh = fresh_starts(p, speeds, g.fig7a_fresh, g.fig7a_t_settle, g.fig7a_window, dt, executor=executor)

    fig, axes = _figure(2, 1, figsize=(7.5, 7.4), sharex=True, height_ratios=(2.4, 1.0))
    top, bottom = axes[0, 0], axes[1, 0]
    for ax in (top, bottom):
        for lo, hi in analysis.unstable_speed_range(p, FIG7A["v_min"], FIG7A["v_max"]):
            ax.axvspan(lo, hi, color="tab:red", alpha=0.07, lw=0)
        ax.grid(alpha=0.3, lw=0.5)
    ok = [r for r in fresh if r[2] == "ok"]
    if ok:
        top.scatter([r[0] for r in ok], [r[3] for r in ok], s=12, color="0.6", zorder=2,
                    label="brute force: fresh starts " + ", ".join(f"{a:g}" for a in g.fig7a_fresh) + " deg")
    for name, marker in (("up", "^"), ("down", "v")):
        o = sweeps[name]
        top.scatter(speeds, o["amp"], marker=marker, s=22, facecolors="none", edgecolors="0.35", zorder=3,
                    label=f"brute force: sweep {name}")
    notes = []
    for k, b in enumerate(branches):
        color = ("tab:blue", "tab:purple")[k % 2]
        _branch_lines(top, b, color, f"continued branch {k + 1}")
        h = b.hopf
        marks = {"fold": ("D", "fold of cycles"), "branch_point": ("o", "branch point (real multiplier +1)"),
                 "liftoff": ("*", "first wheel lift-off"), "torus": ("h", "torus"), "period_doubling": ("p", "period doubling")}
        for kind, (m, text) in marks.items():
            evs = [e for e in b.events if e.kind == kind]
            if evs:
                top.scatter([e.v for e in evs], [e.roll_amplitude_deg for e in evs], marker=m, s=55, color="k",
                            facecolors="gold", zorder=8, label=text if k == 0 else None)
        largest = [max(abs(mu) for j, mu in enumerate(pt.multipliers) if j != int(np.argmin(np.abs(pt.multipliers - 1))))
                   for pt in b.points]
        bottom.plot(b.v, largest, color=color, lw=1.2)
        evtxt = "; ".join(f"{e.kind.replace('_', ' ')} {e.v:.2f} m/s ({e.roll_amplitude_deg:.1f} deg)" for e in b.events
                          if e.kind not in ("stability_change", "hopf"))
        notes.append(f"branch {k + 1}: {len(b.points)} orbits, {b.stop_reason}; {evtxt}")
        vs = np.linspace(h.v, h.v + 0.6 * math.copysign(1, -h.l1 * h.dre_dv * h.omega), 30)
        top.plot(vs, [math.degrees(h.amplitude(v)[2]) for v in vs], color=color, lw=0.8, ls=":", zorder=5)
    for hp in analysis.hopf_points(p, FIG7A["v_min"], FIG7A["v_max"]):
        c = analysis.criticality(p, hp.v)
        top.plot([c.v], [0.0], marker="s", ms=7, color="k", zorder=7)
        top.annotate(f"Hopf {c.v:.2f} m/s\nl1 = {c.l1:.2e}\n({'sub' if c.subcritical else 'super'}critical)",
                     (c.v, 0.0), xytext=(4 if c.dre_dv > 0 else -8, 14), textcoords="offset points", fontsize=7,
                     ha="left" if c.dre_dv > 0 else "right")
    top.axhline(math.degrees((p.free_length - p.h) / p.b), color="0.3", lw=0.7, ls=":")
    top.set_ylabel("roll amplitude max|$\\varphi$| [deg]")
    top.set_ylim(-1.0, max(g.fig7a_fresh) + 6.0)
    top.legend(fontsize=6.3, loc="upper center", ncol=2, framealpha=0.9)
    top.set_title(f"4 DoF, k = {p.k:g} N/m: continued limit cycles and brute force (cf. {PAPER}, Fig. 7a)",
                  fontsize=9)
    bottom.axhline(1.0, color="k", lw=0.8)
    bottom.set_yscale("log")
    bottom.set_ylabel("largest non-trivial\n|Floquet multiplier|")
    bottom.set_xlabel("towing speed v [m/s]")
    bottom.set_xlim(speeds[0] - 1, speeds[-1] + 1)
    _caption(fig, f"Shooting on the RK4 kernel with {g.cont_steps} steps per period, pseudo-arclength continuation "
                  f"({t_cont:.0f} s); stable cycles solid, unstable dashed; dotted near the Hopf points: the "
                  f"normal-form amplitude from l1. Beyond the first lift-off (star) the wheel loads touch zero and the "
                  f"model is smooth only through eps = {p.eps * 1e3:g} mm (halving it changes the branch by < 0.1 %). "
                  f"Brute force (grey): {g.fig7a_t_settle:g} s per speed, dt = {dt * 1e3:g} ms (runs that rolled over "
                  f"are not shown; see fig7a_bifurcation). Dotted horizontal: static "
                  f"lift-off roll (L0 - h)/b.\n" + "\n".join(notes) + "\n" + _full_params_text(p))
    return _save(fig, out_dir, "fig7a_continuation.png")


def fig7c_criticality(out_dir: Path | str, quick: bool = False, executor=None) -> Path:
    """Where the loss of stability is dangerous: the sense of the Hopf points over (e, f) (beyond the paper).

    Blue: every Hopf point in 1-60 m/s supercritical (small stable cycles, amplitude ~ sqrt(v - v_H));
    red: at least one subcritical (unstable cycles around the stable rectilinear motion: a finite
    kick can start large rocking below the critical speed, and amplitude jumps at the edge). Grey:
    no Hopf point (stable, or a static instability). Hatched: the lift-off domain, where the cycle
    born at the lowest Hopf point reaches static wheel lift-off within ``FIG7C['liftoff_dv']`` m/s
    (normal-form estimate). Contours: the lowest Hopf speed.
    """
    g = QUICK if quick else FULL
    p = TrailerParams()
    c7 = FIG7C
    es = np.linspace(c7["e_min"], c7["e_max"], g.crit_n_e)
    fs = np.linspace(c7["f_min"], c7["f_max"], g.crit_n_f)
    t0 = time.perf_counter()
    chart = criticality_chart(p, es, fs, c7["v_min"], c7["v_max"], g.crit_resolution, executor=executor)
    elapsed = time.perf_counter() - t0
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, axes = _figure(figsize=(7.2, 6.2))
    ax = axes[0, 0]
    de, df = es[1] - es[0], fs[1] - fs[0]
    extent = (es[0] - de / 2, es[-1] + de / 2, fs[0] - df / 2, fs[-1] + df / 2)
    ax.imshow(chart["kind"], origin="lower", aspect="auto", extent=extent, vmin=0, vmax=2,
              cmap=ListedColormap(["#d9d9d9", "#6baed6", "#e53935"]))
    lift = np.nan_to_num(chart["liftoff_dv"], nan=np.inf) < c7["liftoff_dv"]
    if lift.any():
        ax.contourf(es, fs, lift.astype(float), levels=[0.5, 1.5], colors="none", hatches=["////"])
    if np.isfinite(chart["v_low"]).sum() > 4:
        cs = ax.contour(es, fs, chart["v_low"], levels=[2, 3, 5, 10, 20, 40], colors="k", linewidths=0.6)
        ax.clabel(cs, fontsize=7, fmt="%g m/s")
    ax.plot([p.e], [p.f], marker="*", ms=12, color="w", mec="k")
    handles = [Patch(color="#6baed6", label="Hopf points all supercritical (l1 < 0)"),
               Patch(color="#e53935", label="a subcritical Hopf point (l1 > 0): dangerous"),
               Patch(color="#d9d9d9", label="no Hopf point in 1-60 m/s"),
               Patch(facecolor="none", hatch="////", label=f"lift-off within {c7['liftoff_dv']:g} m/s of the lowest Hopf point")]
    ax.legend(handles=handles, fontsize=7.5, loc="upper right", framealpha=0.9)
    ax.set_xlabel("e: centre of mass ahead of the axle [m]")
    ax.set_ylabel("f: centre of mass above the hitch / roll axis [m]")
    ax.set_title("Criticality of the Hopf points over (e, f), 4 DoF (beyond the paper's Fig. 7b)", fontsize=9.5)
    sub = chart["kind"] == 2
    msg = (f"subcritical at {sub.sum()} of {(chart['kind'] > 0).sum()} grid points with a Hopf point, for "
           f"f <= {fs[sub.any(axis=1)].max():.2f} m" if sub.any() else "no subcritical point on this grid")
    _caption(fig, f"Grid {len(es)} x {len(fs)} ({elapsed:.0f} s); at each point the Hopf points of the rectilinear motion in "
                  f"{c7['v_min']:g}-{c7['v_max']:g} m/s (hopf_points, {g.crit_resolution:g} m/s scan) and their first "
                  f"Lyapunov coefficient (projection formula on the nonlinear right-hand side); {msg}. Contours: lowest "
                  f"Hopf speed. Star: the Fig. 5 default (1, 1) m. Horvath & Takacs (2022, doi:10.1007/s11071-021-07120-9) "
                  f"report subcritical Hopf points for higher centres of gravity.\n" + _full_params_text(p))
    return _save(fig, out_dir, "fig7c_criticality.png")


# ---------------------------------------------------------------------------------------------

FIGURES = {
    "fig2a": fig2a_suitcase_rocking,
    "fig2b": fig2b_suitcase_basin,
    "fig5a": fig5a_stiffness,
    "fig5b": fig5b_speed,
    "fig6": fig6_rocking,
    "fig7a": fig7a_bifurcation,
    "fig7b": fig7b_ef_chart,
    "fig7a_cont": fig7a_continuation,
    "fig7c": fig7c_criticality,
}


def main(argv: Sequence[str] | None = None) -> list[Path]:
    parser = argparse.ArgumentParser(prog="python -m trailer_gym.figures",
                                     description=f"Draw the figures 2 and 5-7 of {PAPER} (and 7a_cont, 7c beyond it) as PNGs.")
    parser.add_argument("--out", default="docs/figures", help="output folder (created if missing)")
    parser.add_argument("--quick", action="store_true", help="coarse grids, short settling (tests, < 30 s)")
    parser.add_argument("--only", nargs="+", choices=sorted(FIGURES), help="draw only these figures")
    parser.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                        help="run the brute-force sweeps as Ray tasks (the [scale] extra): on this machine, or on the "
                             "cluster at ADDRESS (auto, ray://HOST:10001); the figures are identical either way")
    args = parser.parse_args(None if argv is None else [str(a) for a in argv])
    _figure(1, 1)  # fail early with the install hint if matplotlib is missing
    executor = None
    if args.ray is not None:
        from trailer_gym.scale import RayExecutor

        executor = RayExecutor(address=None if args.ray == "local" else args.ray)
    paths = []
    t_all = time.perf_counter()
    for name in args.only or FIGURES:
        t0 = time.perf_counter()
        fn = FIGURES[name]
        extra = {"executor": executor} if "executor" in inspect.signature(fn).parameters else {}
        path = fn(args.out, quick=args.quick, **extra)
        paths.append(path)
        print(f"{path}  ({time.perf_counter() - t0:.1f} s)", flush=True)
    print(f"total {time.perf_counter() - t_all:.1f} s", flush=True)
    return paths


if __name__ == "__main__":
    main(sys.argv[1:])
