"""The benchmark protocol: fixed, disjoint seed blocks, used by every controller the same way.

==============  ====================  =====================================================================
block           seeds                 used for
==============  ====================  =====================================================================
training        0 .. 9999             training runs (``train.py --seed s`` seeds its members s, s+1, ...,
                                      later episodes continue those streams); ``RUN_SEEDS`` 0-9 are the
                                      ten training seeds per (env, algo); baseline tuning uses
                                      ``TUNING_SEEDS`` 0-31 inside this block (best_constant, the LQR
                                      force weight, the skyhook gain, the sway thresholds)
validation      10000 .. 10099        choosing the committed agent (the EvalCallback's fixed episodes
                                      start at ``VALIDATION_SEED``)
test            20000 .. 20099        the held-out episodes every controller is reported on, once
                                      (evaluate.py's default ``--seed`` is ``TEST_SEED``); never used to
                                      tune or select
==============  ====================  =====================================================================

Why: a controller tuned or selected on the episodes it is scored on reports an optimistic number;
fixing the blocks in one place makes every row meet the same 100 test episodes, and 100 episodes
bound a 0-failure rate by a 95 % Wilson interval of [0, 3.7] % (32 episodes: [0, 10.7] %).
Failure rates get the Wilson score interval (scipy's ``binomtest(...).proportion_ci``, through
``trailer_gym.rl.metrics.rate_ci`` for outcome arrays, ``wilson`` here for counts); returns get rliable's IQM with stratified bootstrap intervals
(``trailer_gym.rl.report``).
"""

from __future__ import annotations

TRAIN_SEEDS = range(0, 10_000)
RUN_SEEDS = range(0, 10)  # training seeds of the multi-seed runs (one run folder each)
TUNING_SEEDS = range(0, 32)  # baseline tuning episodes (reset seeds), inside TRAIN_SEEDS
VALIDATION_SEEDS = range(10_000, 10_100)
TEST_SEEDS = range(20_000, 20_100)
VALIDATION_SEED = VALIDATION_SEEDS.start  # the first episode seed of each block
TEST_SEED = TEST_SEEDS.start
TEST_EPISODES = len(TEST_SEEDS)
CONFIDENCE = 0.95

BLOCKS = {"train": TRAIN_SEEDS, "validation": VALIDATION_SEEDS, "test": TEST_SEEDS}


def block_of(seed: int) -> str:
    """The block ('train', 'validation', 'test') holding an episode seed; outside all three: an error."""
    for name, block in BLOCKS.items():
        if seed in block:
            return name
    raise ValueError(f"seed {seed} lies in no protocol block (train {TRAIN_SEEDS.start}..{TRAIN_SEEDS.stop - 1}, "
                     f"validation {VALIDATION_SEEDS.start}..{VALIDATION_SEEDS.stop - 1}, "
                     f"test {TEST_SEEDS.start}..{TEST_SEEDS.stop - 1})")


def check_tuning_seeds(seeds) -> list[int]:
    """``seeds`` as a list, after checking that each lies in the training block (tuning on validation
    or test episodes is an error naming the seed)."""
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("seeds: need at least one tuning seed from the training block 0..9999")
    bad = [s for s in seeds if s not in TRAIN_SEEDS]
    if bad:
        raise ValueError(f"seeds: tuning seeds must lie in the training block {TRAIN_SEEDS.start}.."
                         f"{TRAIN_SEEDS.stop - 1}, got {bad[:5]}")
    return seeds


def wilson(failures: int, episodes: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval (low, high) of a rate of ``failures`` in ``episodes`` (scipy's binomtest)."""
    from scipy.stats import binomtest

    if not (isinstance(episodes, int) and episodes >= 1):
        raise ValueError(f"episodes must be an integer >= 1, got {episodes!r}")
    if not (isinstance(failures, int) and 0 <= failures <= episodes):
        raise ValueError(f"failures must be an integer in [0, episodes = {episodes}], got {failures!r}")
    ci = binomtest(failures, episodes).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)
