"""Simulator speed: simulated seconds per wall second at dt = 1 ms (median of repeats).

    python bench/bench_trailer.py [--repeats 7] [--batch 256]

Prints one trailer (serial kernel) and a batch (parallel kernel, aggregate over members), for the
4-DoF default trailer and the rigid-hitch 3-DoF model, each while crossing an obstacle.
"""

import argparse
import statistics
import time

import numpy as np

from trailer_gym import Obstacle, TrailerParams, initial_state
from trailer_gym.dynamics import trailer as core


def sim_rate(params: TrailerParams, n: int, t_sim: float, repeats: int, dt: float = 1e-3) -> float:
    p = np.tile(params.to_array(), (n, 1))
    o = np.tile(Obstacle(0.05, distance=5.0).to_array(params.l), (n, 1))
    x0 = np.tile(initial_state(20.0, phi=0.01), (n, 1))
    steps = round(t_sim / dt)
    core.step(x0, 0.0, p, o, dt, 10)  # compile / warm up
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        _, _, status, _ = core.step(x0, 0.0, p, o, dt, steps)
        wall = time.perf_counter() - start
        assert np.all(status == core.OK)
        rates.append(n * t_sim / wall)
    return statistics.median(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--batch", type=int, default=256)
    args = parser.parse_args()
    import numba

    print(f"numba threads: {numba.get_num_threads()}; dt = 1 ms; median of {args.repeats}")
    for name, params in (("4-DoF", TrailerParams()), ("3-DoF rigid hitch", TrailerParams(k1=float("inf"), k=75000))):
        single = sim_rate(params, 1, 20.0, args.repeats)
        batch = sim_rate(params, args.batch, 2.0, args.repeats)
        print(f"{name:18s} single: {single:8.0f} x real time   batch {args.batch}: {batch:8.0f} x real time (aggregate)")


if __name__ == "__main__":
    main()
