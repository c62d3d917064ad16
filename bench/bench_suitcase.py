"""Cost of one simulated second of the rigid suitcase (dt = 1 ms, median of repeats).

    python bench/bench_suitcase.py [--repeats 7]

Three cases of the default SuitcaseParams: rolling on both wheels, rocking over a 2 cm obstacle at
1.2 m/s (impacts and lift-offs located), and the planar Suherman oracle for comparison.
"""

import argparse
import statistics
import time

from trailer_gym.suitcase import SuitcaseObstacle, SuitcaseParams, planar_rocking, simulate_suitcase


def cost(fn, t_sim: float, repeats: int) -> float:
    fn()
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - start)
    return statistics.median(walls) / t_sim


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    P = SuitcaseParams()
    cases = {
        "both wheels down, 1 m/s": (lambda: simulate_suitcase(P, 5.0, speed=1.0, record_every=100), 5.0),
        "rocking over 2 cm, 1.2 m/s": (lambda: simulate_suitcase(P, 5.0, speed=1.2, obstacle=SuitcaseObstacle(0.02),
                                                                  record_every=100), 5.0),
        "planar Suherman DDE": (lambda: planar_rocking(11.0), 11.0),
    }
    for name, (fn, t_sim) in cases.items():
        c = cost(fn, t_sim, args.repeats)
        print(f"{name:30s} {c * 1e3:7.2f} ms per simulated second ({1 / c:6.0f} x real time)")


if __name__ == "__main__":
    main()
