"""Simulator speed: simulated seconds per wall second at dt = 1 ms (median of repeats).

    python bench/bench_trailer.py [--repeats 7] [--batch 256]

For the 4-DoF default trailer and the rigid-hitch 3-DoF model, each crossing an obstacle, it prints
the raw kernel (``trailer_gym.trailer.kernel.step``: no records) and the user API (``simulate``
for one trailer, ``simulate_batch`` for the batch, both with their default records every 10 ms),
and the API's speed as a ratio of the kernel's in the same run. One trailer runs the serial kernel,
the batch the parallel one (aggregate over members).
"""

import argparse
import statistics
import time

import numpy as np

from trailer_gym import Obstacle, TrailerParams, initial_state, simulate, simulate_batch
from trailer_gym.trailer import kernel as core

DT = 1e-3
OBSTACLE = Obstacle(0.05, distance=5.0)


def _median_rate(run, sim_seconds: float, repeats: int) -> float:
    run()  # compile / warm up
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        rates.append(sim_seconds / (time.perf_counter() - start))
    return statistics.median(rates)


def kernel_rate(params: TrailerParams, n: int, t_sim: float, repeats: int) -> float:
    p = np.tile(params.to_array(), (n, 1))
    o = np.tile(OBSTACLE.to_array(params.l), (n, 1))
    x0 = np.tile(initial_state(20.0, phi=0.01), (n, 1))

    def run():
        _, _, status, _ = core.step(x0, 0.0, p, o, DT, round(t_sim / DT))
        assert np.all(status == core.OK)

    return _median_rate(run, n * t_sim, repeats)


def api_rate(params: TrailerParams, n: int, t_sim: float, repeats: int) -> float:
    x0 = initial_state(20.0, phi=0.01)

    def run():
        if n == 1:
            results = [simulate(params, t_sim, dt=DT, x0=x0, obstacle=OBSTACLE)]
        else:
            results = simulate_batch(params, t_sim, dt=DT, x0=np.tile(x0, (n, 1)), obstacle=[OBSTACLE] * n)
        assert all(r.ok for r in results)

    return _median_rate(run, n * t_sim, repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--batch", type=int, default=256)
    args = parser.parse_args()
    import numba

    print(f"numba threads: {numba.get_num_threads()}; dt = 1 ms; median of {args.repeats}; x real time")
    print(f"{'model':18s} {'members':>7s} {'kernel':>8s} {'API':>8s} {'API/kernel':>10s}")
    for name, params in (("4-DoF", TrailerParams()), ("3-DoF rigid hitch", TrailerParams(k1=float("inf"), k=75000))):
        for n, t_sim in ((1, 20.0), (args.batch, 2.0)):
            kernel, api = kernel_rate(params, n, t_sim, args.repeats), api_rate(params, n, t_sim, args.repeats)
            print(f"{name:18s} {n:7d} {kernel:8.0f} {api:8.0f} {api / kernel:10.2f}", flush=True)


if __name__ == "__main__":
    main()
