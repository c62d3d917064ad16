"""The README's rendered frames: ``python -m trailer_gym.envs.snapshots [DIRECTORY]`` (needs the [render] extra)."""

from __future__ import annotations

import argparse
import os

import gymnasium as gym
import numpy as np

from trailer_gym.envs.rendering import import_pygame

FIGURES = {  # short name: (env id, reset options, steps, constant action); one frame after the obstacle hit
    "trailer_speed": ("trailer_gym/TrailerSpeed-v0", {"d0": 0.2, "distance": 3.0, "side": "left"}, 45, 0.0),
    "trailer_damper": ("trailer_gym/TrailerHitchDamper-v0", {"d0": 0.2, "distance": 3.0, "side": "right"}, 12, -0.5),
    "suitcase_speed": ("trailer_gym/SuitcaseSpeed-v0", {"d0": 0.012, "distance": 0.5, "side": "left"}, 14, 0.0),
}


def save_figures(directory: str = "docs/figures") -> list[str]:
    """Render one representative frame per environment to ``directory/render_<short>.png`` (the ids
    are registered: importing trailer_gym, this module's package, did it)."""
    pg = import_pygame()
    os.makedirs(directory, exist_ok=True)
    paths = []
    for short, (env_id, options, steps, action) in FIGURES.items():
        env = gym.make(env_id, render_mode="rgb_array")
        env.reset(seed=0, options=options)
        frame = env.render()
        for _ in range(steps):  # render every step: the wheel trail is built from the rendered frames
            _, _, terminated, truncated, _ = env.step(np.array([action], dtype=np.float32))
            frame = env.render()
            if terminated or truncated:
                break
        env.close()
        path = os.path.join(directory, f"render_{short}.png")
        pg.image.save(pg.surfarray.make_surface(np.transpose(frame, (1, 0, 2))), path)
        paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> list[str]:
    """``python -m trailer_gym.envs.snapshots [DIRECTORY]``: redraw the README's rendered frames."""
    parser = argparse.ArgumentParser(prog="python -m trailer_gym.envs.snapshots",
                                     description="Render one representative frame per environment "
                                                 "(render_<env>.png; needs the [render] extra).",
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("directory", nargs="?", default="docs/figures", help="output folder")
    args = parser.parse_args(argv)
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    paths = save_figures(args.directory)
    for p in paths:
        print(p)
    return paths


if __name__ == "__main__":
    main()
