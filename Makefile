# One venv, made here, holds everything; every target that runs code depends on it.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl
# Test tiers: pytest-xdist workers (the machine has 2 cores) and the slowest tests listed.
JOBS ?= 2
PYTEST := $(BIN)/python -m pytest -q -n $(JOBS) --durations=15

.PHONY: demo test test-fast test-all lint sysdeps clean-venv

# Headless rendering (videos) needs Mesa's EGL; install it when missing and we are root.
sysdeps:
	@if ! ldconfig -p | grep -q libEGL_mesa; then \
		if [ "$$(id -u)" = 0 ]; then \
			apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
				libegl1 libegl-mesa0 libgl1-mesa-dri libglx-mesa0 >/dev/null; \
		else echo "warning: Mesa EGL missing (apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri); videos will fail"; fi; \
	fi

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev]'
	@touch $(STAMP)

demo: sysdeps $(STAMP)
	$(BIN)/skillchain evaluate tasks/kitchen.yaml --policy skills --episodes 5 --seed 0 \
		--video runs/demo/kitchen.mp4 --plot runs/demo/kitchen.png --json runs/demo/kitchen.json

# No simulator: pure logic and CLI error paths; a test that builds a MuJoCo scene here fails.
test-fast: $(STAMP)
	$(PYTEST) -m "not mujoco and not slow"

# The default suite (what CI runs): everything but the tests marked slow.
test: sysdeps $(STAMP)
	$(PYTEST) -m "not slow"

test-all: sysdeps $(STAMP)
	$(PYTEST)

# lint-imports checks the layer contracts of pyproject.toml ([tool.importlinter]).
lint: $(STAMP)
	$(BIN)/ruff check skillchain tests benchmarks
	$(BIN)/ruff format --check skillchain tests benchmarks
	$(BIN)/mypy skillchain benchmarks
	$(BIN)/lint-imports

clean-venv:
	rm -rf $(VENV)
