# touchpath: one-command set-up, tests, lint, services and the demo.
SHELL := /bin/bash
.DEFAULT_GOAL := help

PYTHON ?= python3.11
# uv as a module of the interpreter: found whether it came from the system or a user install.
UV := $(PYTHON) -m uv
VENV := .venv
BIN := $(VENV)/bin
SCENE ?= part_extraction
CELL ?= cell1
export UV_PYTHON_DOWNLOADS := never
export UV_PYTHON := $(PYTHON)
export MUJOCO_GL ?= egl

.PHONY: help setup test test-fast test-slow lint format up demo bench clean

help:
	@echo "make setup   create .venv with uv (installs uv when missing)"
	@echo "make test    set up, then run the whole test suite"
	@echo "make lint    ruff check, ruff format --check, mypy, import contracts (lint-imports)"
	@echo "make up      start the simulator server and the planner service (SCENE=, CELL=, SECURE=DIR)"
	@echo "make demo    start both services, correct the three paper tasks, write runs/"

# The workspace members (each a folder with its own pyproject.toml; see pyproject.toml).
MEMBERS := protocol bridge scenes planner simulator touchpath bench

# The stamp makes a repeated `make setup` a no-op unless the lock or a project changed.
# --all-packages: every workspace member (the root alone leaves out touchpath-bench).
$(VENV)/.stamp: pyproject.toml uv.lock $(MEMBERS:%=%/pyproject.toml)
	@$(UV) --version >/dev/null 2>&1 || $(PYTHON) -m pip install --user --quiet "uv>=0.5"
	$(UV) sync --frozen --all-packages --all-extras
	@touch $@

setup: $(VENV)/.stamp

# The whole suite, slow reproduction tests included: CI runs exactly this.
test: setup
	$(BIN)/pytest -q

test-fast: setup
	$(BIN)/pytest -m "not slow and not integration" -q

test-slow: setup
	$(BIN)/pytest -m slow -q

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(BIN)/lint-imports

# Both services of one cell in the foreground; Ctrl-C stops both. Plain loopback TCP for
# development; SECURE=DIR (a `touchpath certs --out DIR` folder) for mutual TLS and access control.
up: setup
	$(BIN)/touchpath up --scene $(SCENE) --cell $(CELL)$(if $(SECURE), --secure $(SECURE))

# From a fresh clone: set up, start both services, correct the three paper tasks, stop.
demo: setup
	$(BIN)/touchpath demo --out runs

format: setup
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
