"""How hard are the default scenarios? Failure shares without control and with hand-written controllers.

    python bench/benchmark_difficulty.py [--episodes 256] [--seed 1000]

Runs full episodes on the native vector envs (each member one episode, no autoreset counted) and
prints, per controller: the share of episodes ending in a failure (roll-over, tip-over, jack-knife,
diverged), the share of the rest still snaking at the end (trailers: |psi| > 3 deg in the last 5 s),
the mean return and the mean speed. Controllers (all on obs_mode="full"):

- TrailerSpeed: none (coast at the desired speed); "brake": brake fully to 6 m/s once |psi_d| > 0.05
  rad/s (a tow-car sway-control rule), then hold.
- TrailerHitchDamper: constant c1 over a grid (the passive damper); "switch": c1 = c1_max while the
  hitch moves away from the centre (u u_d > 0), c1_min otherwise (a semi-active on-off law).
- SuitcaseSpeed: none; "slow": slow to 0.6 m/s once |roll rate| > 1 rad/s; "careful": walk at
  0.6 m/s throughout.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import trailer_gym  # noqa: F401
from trailer_gym.envs.suitcase import SuitcaseTask
from trailer_gym.envs.trailer_task import TrailerTask


def run(env_id: str, policy, episodes: int, seed: int, **kwargs) -> dict:
    env = gym.make_vec(env_id, num_envs=episodes, vectorization_mode="vector_entry_point", **kwargs)
    obs, _ = env.reset(seed=seed)
    task = env.task
    scales = np.array([task.SCALES[n] for n in task.obs_names])
    names = {n: k for k, n in enumerate(task.obs_names)}
    alive = np.ones(episodes, bool)
    failed = np.zeros(episodes, bool)
    returns = np.zeros(episodes)
    speed_sum = np.zeros(episodes)
    late_psi = np.zeros(episodes)
    state = {"latch": np.zeros(episodes, bool)}
    steps = env.max_episode_steps
    for t in range(steps):
        raw = obs * scales
        action = policy(raw, names, state).reshape(episodes, 1).astype(np.float32)
        obs, r, term, trunc, info = env.step(action)
        returns += np.where(alive, r, 0.0)
        speed_sum += np.where(alive, info["speed"], 0.0)
        failed |= alive & term
        if "psi" in names and t * 0.05 >= steps * 0.05 - 5.0:
            late_psi = np.where(alive, np.maximum(late_psi, np.abs(raw[:, names["psi"]])), late_psi)
        alive &= ~(term | trunc)
    snaking = (~failed) & (np.degrees(late_psi) > 3.0)
    return {"failed": failed.mean(), "snaking": snaking.mean(), "return": returns.mean(),
            "speed": speed_sum.sum() / max(1, (speed_sum > 0).sum()) / steps}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=256)
    parser.add_argument("--seed", type=int, default=1000)
    args = parser.parse_args()
    n, seed = args.episodes, args.seed

    def coast(raw, names, state):
        return np.zeros(len(raw))

    def brake(raw, names, state):
        state["latch"] |= np.abs(raw[:, names["psi_d"]]) > 0.05
        return np.where(state["latch"] & (raw[:, names["v"]] > 6.0), -1.0, 0.0)

    print(f"{n} episodes each, seeds {seed}..{seed + n - 1}")
    print("TrailerSpeed-v0")
    for name, pol in (("none", coast), ("brake", brake)):
        print(f"  {name:8s}", {k: round(float(v), 3) for k, v in run("trailer_gym/TrailerSpeed-v0", pol, n, seed).items()})

    print("TrailerHitchDamper-v0")
    best = None
    for c in np.linspace(-1, 1, 11):
        res = run("trailer_gym/TrailerHitchDamper-v0", lambda raw, names, state, c=c: np.full(len(raw), c), n, seed)
        c1 = (c + 1) / 2 * 20000
        print(f"  constant c1 = {c1:7.0f} N s/m", {k: round(float(v), 3) for k, v in res.items()})
        best = max(best or (res["return"], c1), (res["return"], c1))

    def switch(raw, names, state):
        return np.where(raw[:, names["u"]] * raw[:, names["u_d"]] > 0, 1.0, -1.0)

    res = run("trailer_gym/TrailerHitchDamper-v0", switch, n, seed)
    print("  switch (on-off)        ", {k: round(float(v), 3) for k, v in res.items()}, f"best constant: {best}")

    def slow(raw, names, state):
        state["latch"] |= np.abs(raw[:, names["omega_x"]]) > 1.0
        return np.where(state["latch"] & (raw[:, names["v"]] > 0.6), -1.0, 0.0)

    def careful(raw, names, state):
        return np.where(raw[:, names["v"]] > 0.6, -1.0, 0.0)

    print("SuitcaseSpeed-v0")
    for name, pol in (("none", coast), ("slow", slow), ("careful", careful)):
        print(f"  {name:8s}", {k: round(float(v), 3) for k, v in run("trailer_gym/SuitcaseSpeed-v0", pol, n, seed).items()})


if __name__ == "__main__":
    main()
