"""The trailer figures: Figs. 5a, 5b, 6, 7a, 7b of Horvath & Takacs (2020), and Fig. 7a continued and Fig. 7c beyond it.

Each ``fig*`` function gets its numbers from ``trailer_gym.trailer.sweeps`` (the scenarios ``FIG6``,
``FIG7A``, ``FIG7B``, ``FIG7C`` live there), draws them and returns the path of the PNG it wrote.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from trailer_gym.figures.common import PAPER, caption, figure, grids, save, trailer_params_text
from trailer_gym.trailer import analysis, sweeps
from trailer_gym.trailer.params import TrailerParams
from trailer_gym.trailer.sweeps import FIG6, FIG7A, FIG7B, FIG7C


def fig5a_stiffness(out_dir: Path | str, quick: bool = False, v: float = 20.0) -> Path:
    """Re of the rightmost root vs suspension stiffness k, rigid hitch (3 DoF), v = 20 m/s (Fig. 5a).

    The c = 0 curve is the setting of eqs. (17)-(18) and uses the yaw-roll subsystem (psi, phi):
    at c = 0 the decoupled pitch root sits on Re = 0 and would mask the lateral curve. The
    c = 6000 N s/m curve (Fig. 5 value) uses all three coordinates (psi, theta, phi).
    """
    scan = sweeps.stiffness_scan(grids(quick).n_k, v)
    ks = scan.k
    k_cr, k_cr1, k_cr2 = scan.critical

    fig, axes = figure(2, 1, figsize=(7.5, 6.8), sharex=True, height_ratios=(1.0, 1.3))
    for ax, zoom in zip(axes[:, 0], (False, True)):
        ax.axhline(0.0, color="k", lw=0.8)
        ax.axvspan(k_cr1, k_cr2, color="tab:red", alpha=0.08, lw=0)
        ax.plot(ks, scan.undamped, color="tab:red", lw=1.8, label="c = 0, yaw-roll subsystem (psi, phi): rightmost root")
        if zoom:
            ax.plot(ks, np.where(np.isfinite(scan.undamped_real), scan.undamped_real, np.nan), color="k", lw=1.2,
                    ls=":", zorder=4, label="c = 0: largest real (divergence) root")
        ax.plot(ks, scan.damped, color="tab:blue", lw=1.5, ls="--", label="c = 6000 N s/m, all of (psi, theta, phi)")
        for kk, style in ((k_cr, ":"), (k_cr1, "-"), (k_cr2, "-")):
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
    caption(fig, "Vertical lines: closed forms (14), (17), (18) (analysis.critical_stiffnesses); k1 = inf. "
                 "At k_cr1 a real root leaves the right half-plane while a complex pair is already unstable, so the "
                 "max-Re curve does not cross zero there (dotted: the real root does). Pitch (theta) is left out of the "
                 "c = 0 curve: undamped, its roots sit on Re = 0.\n" + trailer_params_text(scan.params.replace(c=0.0)))
    return save(fig, out_dir, "fig5a_stiffness.png")


def fig5b_speed(out_dir: Path | str, quick: bool = False) -> Path:
    """Re of the rightmost root vs towing speed v, default 4-DoF model (Fig. 5b)."""
    p = TrailerParams()
    scan = sweeps.speed_scan(p, 1.0, 40.0, grids(quick).n_v)
    vs, re = scan.v, scan.rightmost

    fig, axes = figure(figsize=(7.5, 4.8))
    ax = axes[0, 0]
    ax.axhline(0.0, color="k", lw=0.8)
    for lo, hi in scan.unstable:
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
    caption(fig, "Window from analysis.unstable_speed_range (sign changes of max Re, refined by Brent's method). "
                 "theta_x, theta_z calibrated so that the window is 10-26 m/s as read off the paper (docs/model.md#inertia-calibration).\n"
                 + trailer_params_text(p))
    return save(fig, out_dir, "fig5b_speed.png")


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
    run = sweeps.fig6_rocking_run()
    p, res, lam, first = run.params, run.result, run.rightmost_root, run.first_liftoff
    static = p.static_wheel_load

    fig, axes = figure(4, 1, figsize=(7.5, 8.0), sharex=True)
    names = ((0, "yaw $\\psi$ [deg]"), (1, "pitch $\\vartheta$ [deg]"), (2, "roll $\\varphi$ [deg]"))
    for ax, (i, label) in zip(axes[:3, 0], names):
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
    extra = [f"v = {FIG6['speed']:g} m/s, initial roll {FIG6['phi0_deg']:g} deg (all rates 0), RK4 dt = "
             f"{FIG6['dt'] * 1e3:g} ms, status: {res.status}",
             f"linear: rightmost root {lam.real:+.3f} {lam.imag:+.2f}i 1/s; first lift-off at "
             f"{'-' if first is None else f'{first:.1f} s'}; last 10 s: max|phi| = {run.final_amplitude_deg:.1f} deg"]
    caption(fig, "c well below ~450 N s/m (above it the 3-DoF rectilinear motion is stable at k = 75 kN/m, docs/model.md#reference-values); "
                 "the wheels lift off alternately (load = 0) once the roll amplitude passes ~(L0-h)/b.\n"
                 + trailer_params_text(p, extra[:1]) + "\n" + extra[1])
    return save(fig, out_dir, "fig6_rocking.png")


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
    g = grids(quick)
    brute = sweeps.fig7a_brute_force(g.fig7a_dv, g.fig7a_t_settle, g.fig7a_window, g.fig7a_fresh, executor=executor)
    p, speeds, fresh = brute.params, brute.speeds, brute.fresh
    scan = sweeps.speed_scan(p, FIG7A["v_min"], FIG7A["v_max"], g.n_v)
    lift_angle = math.degrees(sweeps.static_liftoff_roll(p))

    fig, axes = figure(2, 1, figsize=(7.5, 7.2), sharex=True, height_ratios=(2.2, 1.0))
    top, bottom = axes[0, 0], axes[1, 0]
    for ax in (top, bottom):
        for lo, hi in scan.unstable:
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
        o = brute.sweeps[name]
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
    bottom.plot(scan.v, scan.rightmost, color="tab:blue", lw=1.6)
    for lo, hi in scan.unstable:
        for edge in (lo, hi):
            if FIG7A["v_min"] < edge < FIG7A["v_max"]:
                bottom.axvline(edge, color="tab:red", lw=0.8, ls="--")
                bottom.annotate(f"{edge:.1f}", (edge, 0.03), xycoords=("data", "axes fraction"), xytext=(3, 0),
                                textcoords="offset points", fontsize=8, color="tab:red")
    bottom.set_ylabel("Re $\\lambda_{max}$ [1/s]")
    bottom.set_xlabel("towing speed v [m/s]")
    bottom.set_xlim(speeds[0] - 1, speeds[-1] + 1)
    caption(fig, f"Each speed: {g.fig7a_t_settle:g} s of RK4 (dt = {FIG7A['dt'] * 1e3:g} ms), amplitude over the last "
                 f"{g.fig7a_window:g} s. Sweeps: continuation from the previous speed's final state, re-seeded "
                 f"with a {FIG7A['seed_deg']:g} deg roll kick where it had settled; the down-sweep starts from "
                 f"{FIG7A['down_start_deg']:g} deg roll. Shaded: linearly unstable. Markers offset +-0.12 m/s. Near "
                 f"the Hopf points growth and decay rates tend to 0, so the transients outlast the settling time and "
                 f"the points there scatter.\n"
                 + trailer_params_text(p))
    return save(fig, out_dir, "fig7a_bifurcation.png")


def fig7b_ef_chart(out_dir: Path | str, quick: bool = False, executor=None) -> Path:
    """(e, f) chart: green where the rectilinear motion is linearly stable at every v in 1..40 m/s (Fig. 7b)."""
    g = grids(quick)
    p = TrailerParams()
    es, fs = sweeps.ef_plane(g.n_e, g.n_f)
    speeds = np.linspace(FIG7B["v_min"], FIG7B["v_max"], g.chart_speeds)
    worst = sweeps.stability_chart(p, es, fs, speeds, executor=executor)
    unstable = worst > 0.0

    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, axes = figure(figsize=(7.0, 5.8))
    ax = axes[0, 0]
    de, df = es[1] - es[0], fs[1] - fs[0]
    ax.imshow(unstable.astype(float), origin="lower", aspect="auto", cmap=ListedColormap(["#4caf50", "#e53935"]),
              vmin=0, vmax=1, extent=(es[0] - de / 2, es[-1] + de / 2, fs[0] - df / 2, fs[-1] + df / 2))
    if 0 < unstable.sum() < unstable.size and min(len(es), len(fs)) >= 3:
        ax.contour(es, fs, worst, levels=[0.0], colors="k", linewidths=0.8)
    ax.plot([p.e], [p.f], marker="*", ms=12, color="w", mec="k", label=f"Fig. 5 default (e, f) = ({p.e:g}, {p.f:g}) m")
    ax.set_xlabel("e: centre of mass ahead of the axle [m]")
    ax.set_ylabel("f: centre of mass above the hitch / roll axis [m]")
    handles = [Patch(color="#4caf50", label="stable for all v in 1-40 m/s"),
               Patch(color="#e53935", label="unstable for some v in 1-40 m/s")]
    handles += ax.get_legend_handles_labels()[0]
    ax.legend(handles=handles, fontsize=8, loc="upper left", framealpha=0.9)
    ax.set_title(f"Linear stability of the rectilinear motion over (e, f), 4 DoF (cf. {PAPER}, Fig. 7b)", fontsize=9.5)
    caption(fig, f"Grid {len(es)} x {len(fs)}; at each point max Re of the rightmost root over {len(speeds)} speeds "
                 f"1-40 m/s (unstable: > 0; a window narrower than {speeds[1] - speeds[0]:.2f} m/s can be missed). "
                 f"Black line: max Re = 0. Unstable fraction of the chart: {unstable.mean():.0%}. Inertias held at their "
                 f"defaults; the default (e, f) lies in the unstable set (its 10-26 m/s window, Fig. 5b).\n"
                 + trailer_params_text(p))
    return save(fig, out_dir, "fig7b_ef_chart.png")


def _branch_lines(ax, branch, color: str, label: str) -> None:
    """The branch's roll amplitude over v: solid where its cycles are stable, dashed where not."""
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


_BRANCH_MARKS = {"fold": ("D", "fold of cycles"), "branch_point": ("o", "branch point (real multiplier +1)"),
                 "liftoff": ("*", "first wheel lift-off"), "torus": ("h", "torus"),
                 "period_doubling": ("p", "period doubling")}


def fig7a_continuation(out_dir: Path | str, quick: bool = False, executor=None) -> Path:
    """Fig. 7a redrawn: the continued limit-cycle branch (``analysis.periodic_orbits``) over the brute force.

    Stable cycles solid, unstable dashed (Floquet multipliers); Hopf points with their first
    Lyapunov coefficient; folds of cycles, branch points and the first wheel lift-off marked. Brute
    force: the sweeps and fresh starts of ``fig7a_bifurcation`` (same settings). Bottom: the largest
    non-trivial Floquet multiplier modulus along the branch.
    """
    g = grids(quick)
    p = sweeps.fig7a_params()
    t0 = time.perf_counter()
    branches = sweeps.continued_branches(p, g.cont_steps, g.cont_ds_max)
    t_cont = time.perf_counter() - t0
    brute = sweeps.fig7a_brute_force(g.fig7a_dv, g.fig7a_t_settle, g.fig7a_window, g.fig7a_fresh, executor=executor)
    speeds, fresh = brute.speeds, brute.fresh
    unstable = analysis.unstable_speed_range(p, FIG7A["v_min"], FIG7A["v_max"])

    fig, axes = figure(2, 1, figsize=(7.5, 7.4), sharex=True, height_ratios=(2.4, 1.0))
    top, bottom = axes[0, 0], axes[1, 0]
    for ax in (top, bottom):
        for lo, hi in unstable:
            ax.axvspan(lo, hi, color="tab:red", alpha=0.07, lw=0)
        ax.grid(alpha=0.3, lw=0.5)
    ok = [r for r in fresh if r[2] == "ok"]
    if ok:
        top.scatter([r[0] for r in ok], [r[3] for r in ok], s=12, color="0.6", zorder=2,
                    label="brute force: fresh starts " + ", ".join(f"{a:g}" for a in g.fig7a_fresh) + " deg")
    for name, marker in (("up", "^"), ("down", "v")):
        top.scatter(speeds, brute.sweeps[name]["amp"], marker=marker, s=22, facecolors="none", edgecolors="0.35",
                    zorder=3, label=f"brute force: sweep {name}")
    notes = []
    for k, b in enumerate(branches):
        color = ("tab:blue", "tab:purple")[k % 2]
        _branch_lines(top, b, color, f"continued branch {k + 1}")
        for kind, (m, text) in _BRANCH_MARKS.items():
            evs = [e for e in b.events if e.kind == kind]
            if evs:
                top.scatter([e.v for e in evs], [e.roll_amplitude_deg for e in evs], marker=m, s=55, color="k",
                            facecolors="gold", zorder=8, label=text if k == 0 else None)
        bottom.plot(b.v, sweeps.largest_nontrivial_multipliers(b), color=color, lw=1.2)
        evtxt = "; ".join(f"{e.kind.replace('_', ' ')} {e.v:.2f} m/s ({e.roll_amplitude_deg:.1f} deg)" for e in b.events
                          if e.kind not in ("stability_change", "hopf"))
        notes.append(f"branch {k + 1}: {len(b.points)} orbits, {b.stop_reason}; {evtxt}")
        top.plot(*sweeps.normal_form_roll(b.hopf), color=color, lw=0.8, ls=":", zorder=5)
    for c in sweeps.hopf_criticalities(p, FIG7A["v_min"], FIG7A["v_max"]):
        top.plot([c.v], [0.0], marker="s", ms=7, color="k", zorder=7)
        top.annotate(f"Hopf {c.v:.2f} m/s\nl1 = {c.l1:.2e}\n({'sub' if c.subcritical else 'super'}critical)",
                     (c.v, 0.0), xytext=(4 if c.dre_dv > 0 else -8, 14), textcoords="offset points", fontsize=7,
                     ha="left" if c.dre_dv > 0 else "right")
    top.axhline(math.degrees(sweeps.static_liftoff_roll(p)), color="0.3", lw=0.7, ls=":")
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
    caption(fig, f"Shooting on the RK4 kernel with {g.cont_steps} steps per period, pseudo-arclength continuation "
                 f"({t_cont:.0f} s); stable cycles solid, unstable dashed; dotted near the Hopf points: the "
                 f"normal-form amplitude from l1. Beyond the first lift-off (star) the wheel loads touch zero and the "
                 f"model is smooth only through eps = {p.eps * 1e3:g} mm (halving it changes the branch by < 0.1 %). "
                 f"Brute force (grey): {g.fig7a_t_settle:g} s per speed, dt = {FIG7A['dt'] * 1e3:g} ms (runs that rolled "
                 f"over are not shown; see fig7a_bifurcation). Dotted horizontal: static "
                 f"lift-off roll (L0 - h)/b.\n" + "\n".join(notes) + "\n" + trailer_params_text(p))
    return save(fig, out_dir, "fig7a_continuation.png")


def fig7c_criticality(out_dir: Path | str, quick: bool = False, executor=None) -> Path:
    """Where the loss of stability is dangerous: the sense of the Hopf points over (e, f) (beyond the paper).

    Blue: every Hopf point in 1-60 m/s supercritical (small stable cycles, amplitude ~ sqrt(v - v_H));
    red: at least one subcritical (unstable cycles around the stable rectilinear motion: a finite
    kick can start large rocking below the critical speed, and amplitude jumps at the edge). Grey:
    no Hopf point (stable, or a static instability). Hatched: the lift-off domain, where the cycle
    born at the lowest Hopf point reaches static wheel lift-off within ``FIG7C['liftoff_dv']`` m/s
    (normal-form estimate). Contours: the lowest Hopf speed.
    """
    g = grids(quick)
    p = TrailerParams()
    c7 = FIG7C
    es, fs = sweeps.ef_plane(g.crit_n_e, g.crit_n_f)
    t0 = time.perf_counter()
    chart = sweeps.criticality_chart(p, es, fs, c7["v_min"], c7["v_max"], g.crit_resolution, executor=executor)
    elapsed = time.perf_counter() - t0
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, axes = figure(figsize=(7.2, 6.2))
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
    caption(fig, f"Grid {len(es)} x {len(fs)} ({elapsed:.0f} s); at each point the Hopf points of the rectilinear motion in "
                 f"{c7['v_min']:g}-{c7['v_max']:g} m/s (hopf_points, {g.crit_resolution:g} m/s scan) and their first "
                 f"Lyapunov coefficient (projection formula on the nonlinear right-hand side); {msg}. Contours: lowest "
                 f"Hopf speed. Star: the Fig. 5 default (1, 1) m. Horvath & Takacs (2022, doi:10.1007/s11071-021-07120-9) "
                 f"report subcritical Hopf points for higher centres of gravity.\n" + trailer_params_text(p))
    return save(fig, out_dir, "fig7c_criticality.png")
