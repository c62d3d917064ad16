"""Fuzz the environment ids: bang-bang actions on randomised episodes, checking the invariants.

    python bench/fuzz_envs.py [--steps 1e7] [--envs 256] [--seed 0] [--ids ID ...]
    python bench/fuzz_envs.py --ids SuitcaseSpeed-v0 --envs 64 --steps 25600 --wheels \
        --env-kwargs '{control_dt: 0.05, substeps: 10}'

Per id it runs native vector envs (SAME_STEP autoreset) with actions that keep their sign with
probability 0.7 (runs of full braking and full acceleration, the hardest inputs), the trailer ids
with domain randomisation and loads up to f = 1.6 m (``HARD_SETTINGS``, under ``--env-kwargs``). It
reports the env steps and episodes, the termination causes, the extreme value of every reward term
against its documented bound (``config.reward_bounds()``) and any non-finite or out-of-space
observation or reward. ``--wheels`` (SuitcaseSpeed) also tracks, after every step, the largest
angular speed and the deepest free wheel below the road (a violation from
``spatial.PENETRATION_LIMIT`` on: the runaway of issue 10); it is a Python loop over the members,
slow. Exit status 1 if any invariant is broken.
"""

from __future__ import annotations

import argparse
import collections
import sys
import time

import gymnasium as gym
import numpy as np
import yaml
from gymnasium.vector import AutoresetMode

import trailer_gym  # noqa: F401
from trailer_gym.registration import ENVS
from trailer_gym.suitcase import spatial as S

HARD_SETTINGS = {  # beyond the defaults: the settings under which the issues' runaways were found
    "trailer_gym/TrailerSpeed-v0": dict(domain_randomization=True, load_height=(0.9, 1.6)),
    "trailer_gym/TrailerHitchDamper-v0": dict(domain_randomization=True, load_height=(0.9, 1.6)),
}


class WheelProbe:
    """The suitcase's largest angular speed [rad/s] and deepest free wheel below the road [m]."""

    def __init__(self):
        self.max_omega = self.deepest_free_wheel = 0.0

    def __call__(self, task) -> None:
        self.max_omega = max(self.max_omega, float(np.max(np.linalg.norm(task.Y[:, 4:7], axis=1))))
        for j in range(task.n):
            heights = S.geometry(task.Y[j], task.params[j], task.O[j])[5]
            for k in range(2):
                if not task.modes[j] & (1 << k):
                    self.deepest_free_wheel = max(self.deepest_free_wheel, -heights[k])


def fuzz(env_id: str, n_steps: int, n_envs: int, seed: int, wheels: bool = False, switch_prob: float = 0.3,
         **env_kwargs) -> dict:
    """``n_steps`` env steps (``n_envs`` per vector step) with actions that flip sign with probability
    ``switch_prob``; ``env_kwargs`` go over ``HARD_SETTINGS``. ``wheels``: add ``max_omega`` and
    ``deepest_free_wheel`` (``WheelProbe``) to the result."""
    env = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point",
                       autoreset_mode=AutoresetMode.SAME_STEP, **{**HARD_SETTINGS.get(env_id, {}), **env_kwargs})
    bounds = env.unwrapped.config.reward_bounds()
    probe = WheelProbe() if wheels else None
    low, high = {t: np.inf for t in bounds}, {t: -np.inf for t in bounds}
    causes: collections.Counter = collections.Counter()
    violations: collections.Counter = collections.Counter()
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    sign = rng.choice([-1.0, 1.0], n_envs)
    steps = episodes = 0
    while steps < n_steps:
        sign = np.where(rng.random(n_envs) < switch_prob, -sign, sign)
        obs, reward, terminated, truncated, info = env.step(sign[:, None].astype(np.float32))
        steps += n_envs
        done = terminated | truncated
        episodes += int(done.sum())
        final = info.get("final_info", {})
        for t in bounds:
            values = reward if t == "total" else info[f"reward_{t}"]
            if t != "total" and final:
                values = np.where(done, final[f"reward_{t}"], values)
            low[t], high[t] = min(low[t], float(values.min())), max(high[t], float(values.max()))
        if final:
            causes.update(str(c) or "ok" for c in final["termination_cause"][terminated])
        violations["non-finite reward"] += int((~np.isfinite(reward)).sum())
        violations["non-finite observation"] += int((~np.isfinite(obs)).any(axis=1).sum())
        violations["observation outside the space"] += int((np.abs(obs) > env.single_observation_space.high).any(axis=1).sum())
        if probe is not None:
            probe(env.unwrapped.task)
    for t, (lo, hi) in bounds.items():
        if not (lo - 1e-9 <= low[t] and high[t] <= hi + 1e-9):
            violations[f"reward_{t} outside [{lo:.4g}, {hi:.4g}]"] += 1
    out = dict(steps=steps, episodes=episodes, causes=dict(causes), low=low, high=high, bounds=bounds)
    if probe is not None:
        violations["free wheel below the road"] += int(probe.deepest_free_wheel >= S.PENETRATION_LIMIT)
        out.update(max_omega=probe.max_omega, deepest_free_wheel=probe.deepest_free_wheel)
    out["violations"] = {k: v for k, v in violations.items() if v}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--steps", type=float, default=1e7, help="env steps per id")
    ap.add_argument("--envs", type=int, default=256, help="members of each vector env")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--ids", nargs="*", default=sorted(ENVS), help="env ids (namespace optional)")
    ap.add_argument("--env-kwargs", default=None, help="YAML dict of env arguments, e.g. '{substeps: 10}'")
    ap.add_argument("--wheels", action="store_true", help="SuitcaseSpeed: track the free wheels' depth (slow)")
    args = ap.parse_args(argv)
    env_kwargs = yaml.safe_load(args.env_kwargs) if args.env_kwargs else {}
    ok = True
    for env_id in args.ids:
        env_id = env_id if "/" in env_id else f"trailer_gym/{env_id}"
        t0 = time.perf_counter()
        out = fuzz(env_id, int(args.steps), args.envs, args.seed, args.wheels and "Suitcase" in env_id, **env_kwargs)
        ok &= not out["violations"]
        print(f"{env_id}: {out['steps']:,} env steps, {out['episodes']:,} episodes, "
              f"{time.perf_counter() - t0:.0f} s; causes {out['causes']}")
        for t, (lo, hi) in out["bounds"].items():
            print(f"  {t:14s} seen [{out['low'][t]:10.4g}, {out['high'][t]:10.4g}]  bound [{lo:.4g}, {hi:.4g}]")
        if "deepest_free_wheel" in out:
            print(f"  max |omega| {out['max_omega']:.3g} rad/s, deepest free wheel {out['deepest_free_wheel']:.3g} m")
        print(f"  violations: {out['violations'] or 'none'}", flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
