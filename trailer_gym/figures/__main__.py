"""The figure CLI: ``python -m trailer_gym.figures [--out DIR] [--quick] [--only NAME ...] [--ray [ADDRESS]]``."""

from __future__ import annotations

import argparse
import inspect
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from trailer_gym.figures import FIGURES
from trailer_gym.figures.common import PAPER, figure


def main(argv: Sequence[str] | None = None) -> list[Path]:
    """Draw the chosen figures (all by default); returns the paths of the PNGs."""
    parser = argparse.ArgumentParser(prog="python -m trailer_gym.figures",
                                     description=f"Draw the figures 2 and 5-7 of {PAPER} (and 7a_cont, 7c beyond it) as PNGs.")
    parser.add_argument("--out", default="docs/figures", help="output folder (created if missing)")
    parser.add_argument("--quick", action="store_true", help="coarse grids, short settling (tests, < 30 s)")
    parser.add_argument("--only", nargs="+", choices=sorted(FIGURES), help="draw only these figures")
    parser.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                        help="run the brute-force sweeps as Ray tasks (the [scale] extra): on this machine, or on the "
                             "cluster at ADDRESS (auto, ray://HOST:10001); the figures are identical either way")
    args = parser.parse_args(None if argv is None else [str(a) for a in argv])
    figure(1, 1)  # fail early with the install hint if matplotlib is missing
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
