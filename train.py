#!/usr/bin/env python
"""Train an agent on a trailer_gym env: ``python train.py --env TrailerSpeed-v0 --algo ppo [--timesteps N]``.

Thin entry point; the logic is in ``trailer_gym/rl/training.py`` (``python train.py --help``).
``python train.py --demo`` runs the end-to-end demo of ``trailer_gym/rl/demo.py``.
"""

import sys

if __name__ == "__main__":
    if "--sweep" in sys.argv[1:]: sys.exit(__import__("trailer_gym.scale.sweep", fromlist=["main"]).main())  # noqa: E701  Ray Tune sweep (docs/scale.md)
    if "--demo" in sys.argv[1:]:  # the end-to-end demo (its own options, see python train.py --demo --help)
        from trailer_gym.rl.demo import main as demo_main

        demo_main([a for a in sys.argv[1:] if a != "--demo"])
    else:
        from trailer_gym.rl.training import main

        main()
