"""Per-episode metrics of recorded rollouts and their intervals: what evaluate.py, the report and
bench/benchmark_difficulty.py measure, in one place (no torch, no SB3).

Per episode: return; failure (any termination) and roll-over / tip-over; peak |phi| and |psi| [deg];
peak load-transfer ratio (trailers); settling time [s] of the snaking: the time after which |psi|
stays below ``SETTLE_DEG`` (0 if it never exceeds it, NaN if it is still above at the end or the
episode failed); mean speed [m/s]; control effort (speed tasks: mean |a| [m/s^2]; damper: mean c1
[N s/m]); and the snaking criterion of the success map and the difficulty benchmark
(``still_snaking``: |psi| above ``SNAKING_LIMIT_DEG`` in the last ``SNAKING_WINDOW_S`` of the episode).

Table: mean and 95 % confidence half-width (Student t over episodes; rates with their Wilson score
interval, scipy.stats.binomtest), in markdown (results.md) and CSV (results.csv).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

SETTLE_DEG = 0.5
SNAKING_WINDOW_S, SNAKING_LIMIT_DEG = 5.0, 3.0  # still snaking: |psi| > 3 deg within the last 5 s
SUCCESS_DEFINITION = (f"success: no failure (roll-over, jack-knife, ...) and no sustained snaking "
                      f"(|psi| < {SNAKING_LIMIT_DEG:g} deg over the last {SNAKING_WINDOW_S:g} s)")


@dataclass
class Rollout:
    """One episode per member of a vector env: (n,) outcomes and (T, n) histories (``hist``: psi, phi
    [rad], speed, c1, acceleration, load_transfer, load_right, load_left, alive), step ``dt`` [s]."""

    dt: float
    returns: np.ndarray
    failed: np.ndarray
    causes: list
    length: np.ndarray
    hist: dict[str, np.ndarray] = field(default_factory=dict)
    damper: bool = False


def still_snaking(ro: Rollout, window_s: float = SNAKING_WINDOW_S, limit_deg: float = SNAKING_LIMIT_DEG) -> np.ndarray:
    """Per member: |psi| above ``limit_deg`` in the last ``window_s`` of its episode (a failed episode
    counts too; callers exclude failures where they count them apart)."""
    w = int(round(window_s / ro.dt))
    out = np.zeros(len(ro.failed), bool)
    for i, L in enumerate(ro.length):
        seg = ro.hist["psi"][max(0, L - w):L, i]
        out[i] = seg.size > 0 and np.degrees(np.abs(seg)).max() > limit_deg
    return out


def episode_metrics(ro: Rollout) -> dict[str, np.ndarray]:
    """The per-episode metrics (``COLUMNS``) of every member of ``ro``."""
    h = ro.hist
    alive = h["alive"]
    mask = lambda a: np.where(alive, a, np.nan)  # noqa: E731
    psi_deg, phi_deg = np.degrees(np.abs(mask(h["psi"]))), np.degrees(np.abs(mask(h["phi"])))
    T, n = alive.shape
    settle = np.full(n, np.nan)
    for i in range(n):
        if ro.failed[i]:
            continue
        above = np.flatnonzero(psi_deg[: ro.length[i], i] >= SETTLE_DEG)
        if above.size == 0:
            settle[i] = 0.0
        elif above[-1] < ro.length[i] - 1:
            settle[i] = (above[-1] + 1) * ro.dt
    rolled = np.array([c == "rolled_over" for c in ro.causes])
    effort = np.nanmean(mask(h["c1"]), axis=0) if ro.damper else np.nanmean(np.abs(mask(h["acceleration"])), axis=0)
    return {"return": ro.returns, "failure_rate": ro.failed.astype(float), "rollover_rate": rolled.astype(float),
            "peak_roll_deg": np.nanmax(phi_deg, axis=0), "peak_yaw_deg": np.nanmax(psi_deg, axis=0),
            "peak_ltr": np.nanmax(mask(h["load_transfer"]), axis=0) if np.isfinite(h["load_transfer"]).any()
            else np.full(n, np.nan),
            "settling_time_s": settle, "settled_rate": np.isfinite(settle).astype(float),
            "mean_speed": np.nanmean(mask(h["speed"]), axis=0), "effort": effort}


def mean_ci(values: np.ndarray) -> tuple[float, float, int]:
    """(mean, 95 % Student t half-width, n) over the finite values."""
    from scipy import stats

    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan, 0
    if v.size == 1:
        return float(v[0]), math.nan, 1
    half = float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return float(v.mean()), half, int(v.size)


def rate_ci(outcomes: np.ndarray) -> tuple[float, float, float, int]:
    """A rate (share of episodes with outcome 1) and its 95 % Wilson score interval (scipy's binomtest):
    (rate, low, high, n); bounded to [0, 1] and not degenerate at 0 or 1 events, unlike a t interval."""
    from scipy.stats import binomtest

    v = np.asarray(outcomes, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan, math.nan, 0
    k = int(round(v.sum()))
    ci = binomtest(k, v.size).proportion_ci(confidence_level=0.95, method="wilson")
    return k / v.size, float(ci.low), float(ci.high), int(v.size)


def _percent(share: float) -> str:
    """A share in percent with two significant digits, never in e-notation (100, not 1e+02)."""
    return f"{share * 100:.2g}" if share * 100 < 99.5 else f"{share * 100:.0f}"


RATES = ("failure_rate", "rollover_rate", "settled_rate")  # binomial outcomes: Wilson intervals

COLUMNS = ["return", "failure_rate", "rollover_rate", "peak_roll_deg", "peak_yaw_deg", "peak_ltr", "settling_time_s",
           "settled_rate", "mean_speed", "effort"]


def write_table(rows: dict[str, dict[str, np.ndarray]], out: Path, title: str, effort_unit: str) -> str:
    """results.csv and results.md in ``out`` (one row per controller); returns the markdown."""
    out.mkdir(parents=True, exist_ok=True)
    def interval(c, values):  # (value, low, high, n)
        if c in RATES:
            return rate_ci(values)
        m, h, n = mean_ci(values)
        return m, m - h, m + h, n

    stats_rows = {name: {c: interval(c, m[c]) for c in COLUMNS} for name, m in rows.items()}
    with open(out / "results.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["controller"] + [x for c in COLUMNS for x in (c, f"{c}_ci95_low", f"{c}_ci95_high", f"{c}_n")])
        for name, s in stats_rows.items():
            w.writerow([name] + [x for c in COLUMNS for x in s[c]])
    header = ["controller", "return", "failure %", "roll/tip-over %", "peak roll deg", "peak yaw deg", "peak LTR",
              "settling s", "settled %", "mean speed m/s", f"effort {effort_unit}"]
    pct = {"failure_rate", "rollover_rate", "settled_rate"}

    def fmt(c, m, lo, hi, n):
        if not math.isfinite(m):
            return "n/a"
        if c in pct:
            return f"{m * 100:.3g} [{_percent(lo)}, {_percent(hi)}]"
        h = hi - m
        return f"{m:.3g} ± {h:.2g}" if math.isfinite(h) else f"{m:.3g}"

    lines = [f"### {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name, s in stats_rows.items():
        lines.append("| " + " | ".join([name] + [fmt(c, *s[c]) for c in COLUMNS]) + " |")
    lines += ["", "mean ± 95 % confidence half-width (Student t over episodes); rates (%) with their 95 % Wilson "
              "score interval [low, high] (binomial); settling time over the settled "
              f"episodes only (|psi| < {SETTLE_DEG} deg for the rest of the episode)."]
    text = "\n".join(lines) + "\n"
    (out / "results.md").write_text(text)
    return text
