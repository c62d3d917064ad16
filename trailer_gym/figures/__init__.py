"""Figures 2, 5-7 of Horvath & Takacs (2020), drawn from trailer_gym's own models, and two beyond it.

    python -m trailer_gym.figures --out docs/figures [--quick] [--only fig2a fig6 fig7a ...] [--ray [ADDRESS]]

Beyond the paper: ``fig7a_cont`` (Fig. 7a with the continued limit-cycle branch, Floquet
stability, folds and lift-off: ``analysis.periodic_orbits``) and ``fig7c`` (the sense of the Hopf
points over (e, f) from the first Lyapunov coefficient: ``analysis.criticality``).

This package only draws. The numbers come from ``trailer_gym.trailer.sweeps`` (Figs. 5-7: linear
stability, simulations, continuation; the scenarios ``FIG6``, ``FIG7A``, ``FIG7B``, ``FIG7C``) and
``trailer_gym.suitcase.basin`` (Fig. 2: the rigid rocking suitcase; ``FIG2A``, ``FIG2B``), which
need no matplotlib. One function per figure (``figures.trailer``, ``figures.suitcase``) returns the
path of the PNG it wrote. The brute-force grids (Figs. 2b, 7a, 7b, 7c) run in chunks: in this
process by default, as Ray tasks with ``--ray`` (bit-identical results). ``--quick`` coarsens every
grid (``figures.common.QUICK``, used by the tests); the physics and the scenarios are the same.
matplotlib is an optional dependency (``pip install trailer_gym[plots]``); it is imported lazily
and drawn on an Agg canvas, so no global backend is changed.
"""

from trailer_gym.figures.suitcase import fig2a_suitcase_rocking, fig2b_suitcase_basin
from trailer_gym.figures.trailer import (fig5a_stiffness, fig5b_speed, fig6_rocking, fig7a_bifurcation, fig7a_continuation,
                                         fig7b_ef_chart, fig7c_criticality)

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

__all__ = ["FIGURES", *(f.__name__ for f in FIGURES.values())]
