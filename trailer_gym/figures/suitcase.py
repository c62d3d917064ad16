"""The suitcase figures: Figs. 2a and 2b of Horvath & Takacs (2020), the rigid rocking suitcase (docs/suitcase.md).

Each ``fig*`` function gets its numbers from ``trailer_gym.suitcase.basin`` (the scenarios ``FIG2A``,
``FIG2B`` live there), draws them and returns the path of the PNG it wrote.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from trailer_gym.figures.common import PAPER, caption, figure, grids, params_text, save
from trailer_gym.suitcase import basin
from trailer_gym.suitcase.basin import FIG2A, FIG2B
from trailer_gym.suitcase.params import SuitcaseParams

_WHEEL_COLORS = {"right": "tab:red", "left": "tab:green"}


def _suitcase_params_text(p: SuitcaseParams, extra: Sequence[str] = ()) -> str:
    return (f"{params_text(p, ('m', 'l', 'b', 'e', 'f', 'H', 'wheel_radius'))} [kg, m]; "
            f"{params_text(p, ('theta_x', 'theta_y', 'theta_z'))} kg m^2; "
            f"{params_text(p, ('restitution', 'settle_speed'))} [1, m/s]" + "".join(f"; {x}" for x in extra))


def _suitcase_column(axes, res, road: np.ndarray, static: float, t_end: float) -> None:
    """One crossing: wheel heights over the road, roll, normal forces; impacts and lift-offs marked."""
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
    g = grids(quick)
    p = basin.fig2_params()
    obstacle = basin.fig2a_obstacle()
    cases = [(v, basin.fig2a_run(v, g.fig2a_record_every)) for v in (FIG2A["survive_speed"], FIG2A["overturn_speed"])]
    static = float(cases[0][1].normal_forces[0, 0])

    fig, axes = figure(3, 2, figsize=(9.5, 7.6), sharex="col", height_ratios=(1.2, 1.0, 1.0))
    for col, (v, res) in enumerate(cases):
        road = basin.road_under_wheels(res, p, obstacle)
        end = FIG2A["t_end"] if res.status == "ok" else min(FIG2A["t_end"], res.status_time + 0.1)
        _suitcase_column(axes[:, col], res, road, static, end)
        kinds = [e.kind for e in res.events]
        settled = basin.settle_time(res)
        outcome = res.status if settled is None else f"settles on both wheels at {settled:.2f} s"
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
    caption(fig, f"trailer_gym.suitcase.simulate_suitcase: non-smooth, non-holonomic rigid model (point contacts, "
                 f"no lateral slip, inelastic impacts e_n = {p.restitution:g}), RK4 dt = {FIG2A['dt'] * 1e3:g} ms "
                 f"with events located inside the step. Cylinder axis {FIG2A['distance']:g} m of belt ahead of the left "
                 f"wheel; grey: the profile a {p.wheel_radius * 2e3:g} mm wheel traces over it. Markers and faint "
                 f"lines: located impacts and lift-offs. The paper's Fig. 2a shows measured marker trajectories of a real "
                 f"suitcase on a conveyor belt; this is the model's picture for the default SuitcaseParams, a "
                 f"documented plausible cabin case, not the paper's (unpublished) one.\n" + _suitcase_params_text(p),
            width=150)
    return save(fig, out_dir, "fig2a_suitcase_rocking.png")


def fig2b_suitcase_basin(out_dir: Path | str, quick: bool = False, executor=None) -> Path:
    """Basin of attraction of the rectilinear motion in the (v, d0) plane (seed Fig. 2b).

    The boundary is ``suitcase.basin_boundary`` (bisection on d0 at each speed), validated by a
    brute-force grid of runs at every ``fig2b_grid_every``-th boundary speed.
    """
    g = grids(quick)
    p = basin.fig2_params()
    chart = basin.fig2b_basin_chart(g.fig2b_speeds, g.fig2b_tol, g.fig2b_grid_every, g.fig2b_grid_d, executor=executor)
    cap, speeds, crit, knee, slope = chart.cap, chart.speeds, chart.critical, chart.knee, chart.tail_exponent
    grid_v, grid_d, alive = chart.grid_speeds, chart.grid_d0, chart.survived

    fig, axes = figure(figsize=(9.5, 5.4))
    ax = axes[0, 0]
    y_lo, y_hi = 0.5, cap * 1e3 * 1.35
    shown = np.clip(chart.curve_d0 * 1e3, y_lo, None)
    ax.fill_between(chart.curve_speeds, y_lo, shown, color="#4caf50", alpha=0.18, lw=0,
                    label="survives (rectilinear motion regained)")
    ax.fill_between(chart.curve_speeds, shown, cap * 1e3, color="#e53935", alpha=0.14, lw=0, label="overturns")
    ax.axhspan(cap * 1e3, y_hi, facecolor="none", edgecolor="0.6", hatch="///", lw=0)
    ax.axhline(cap * 1e3, color="0.4", lw=0.8)
    ax.text(FIG2B["v_max"], math.sqrt(cap * 1e3 * y_hi), f"d0 cap 1.5 r_w = {cap * 1e3:g} mm (not simulated above) ",
            ha="right", va="center", fontsize=7.5, color="0.25", bbox=dict(facecolor="w", edgecolor="none", pad=1.0))
    ax.plot(chart.curve_speeds, shown, color="k", lw=1.5,
            label=f"boundary d0_crit(v): bisection, tol {chart.tol * 1e3:g} mm")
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
    caption(fig, f"Obstacle under the left wheel, {FIG2A['distance']:g} m ahead; a run survives if it does not "
                 f"overturn within {FIG2B['t_end']:g} s. {len(speeds)} bisected speeds{knee_text}{slope_text}. Brute force: "
                 f"{alive.size} runs on {len(grid_v)} speeds x {len(grid_d)} log-spaced d0, {chart.disagreements} "
                 f"disagree with the boundary. d0 is capped at 1.5 wheel radii: the profile's entry slope "
                 f"2 sqrt(r_w r0)/(r_w - r0) grows without bound towards 2 r_w (6.9 at the cap). The paper's Fig. 2b "
                 f"is measured on a real suitcase (parameters unpublished); the default SuitcaseParams is a "
                 f"documented plausible cabin case, so only the trend (the basin shrinks with v) compares, not the numbers.\n"
                 + _suitcase_params_text(p), width=150)
    return save(fig, out_dir, "fig2b_suitcase_basin.png")
