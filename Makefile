# Every target sets itself up on a fresh machine: `make demo` and `make test` are the README's two
# commands. python3 resolves to 3.12 through .python-version (pyenv); lerobot 0.6 needs >= 3.12.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= egl
export HF_HUB_OFFLINE ?= 1
# Bytecode caching on even where the shell turns it off: torch's and LeRobot's imports compile ~4,000
# modules (~10 s) in every process without .pyc files (each test worker, each demo run).
export PYTHONDONTWRITEBYTECODE :=

.PHONY: setup demo test test-fast speed expert-report lint

$(STAMP): pyproject.toml
	$(PY) -m uv --version >/dev/null 2>&1 || $(PY) -m pip install --quiet uv
	$(PY) -m uv venv $(VENV) --python 3.12 --allow-existing
	$(PY) -m uv pip install --python $(BIN)/python -e '.[dev]'
	touch $@

setup: $(STAMP)

demo: setup  ## the main job: 3 fish through the noisy S-track -> outputs/demo/
	$(BIN)/fishbot-demo

test: setup  ## lint (incl. docstrings), type check, then the whole suite on both cores, slowest first
	$(BIN)/ruff check fishbot tests scripts experiments lerobot_policy_fishbot
	$(BIN)/mypy
	$(BIN)/python -m pytest -n 2 --dist=worksteal --durations=15

test-fast: setup  ## the edit loop (< 2 min): lint, then every test not marked slow (one toy end to end)
	$(BIN)/ruff check fishbot tests scripts experiments lerobot_policy_fishbot
	$(BIN)/python -m pytest -n 2 --dist=worksteal -m "not slow" --durations=10

speed: setup  ## env step vs raw MuJoCo loop, side by side (the other speed_*.py scripts: docs/speed.md)
	$(BIN)/python scripts/speed_env.py

expert-report: setup  ## expert gate rates per track, mode and school size
	$(BIN)/python experiments/expert_rates/run.py

lint: setup
	$(BIN)/ruff format --check fishbot tests scripts experiments lerobot_policy_fishbot
	$(BIN)/ruff check fishbot tests scripts experiments lerobot_policy_fishbot
