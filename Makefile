# Quick start: `make demo` (main job) and `make test` (test suite); each sets up .venv itself.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast bench figures regenerate clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet torch==2.13.0  # the CPU build on this disk; an unpinned torch pulls CUDA
	$(PY) -m pip install --quiet -e ".[dev,train,zoo,scale,report]"
	touch $(STAMP)

demo: $(STAMP)  ## main job: train PPO on TrailerSpeed-v0, evaluate it against the baselines -> runs/demo/
	$(PY) train.py --demo

figures: $(STAMP)  ## the paper's stability analysis and simulations as figures in docs/figures
	$(PY) -m trailer_gym.figures --out docs/figures

test: $(STAMP)
	$(PY) -m pytest -q

test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

bench: $(STAMP)
	$(PY) bench/bench_trailer.py
	$(PY) bench/bench_suitcase.py
	$(PY) bench/bench_envs.py
	$(PY) bench/bench_training.py
	$(PY) bench/bench_sweep.py
	$(PY) bench/fuzz_envs.py --steps 1e6

regenerate: $(STAMP)  ## rewrite the generated equations of motion
	$(PY) -m trailer_gym.trailer.derivation

clean:
	rm -rf $(VENV) .pytest_cache
