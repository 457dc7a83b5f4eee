# stride — `make demo` runs the main job, `make test` runs every check.
# Both set up what they need themselves: the Debian packages (when root), the virtual environment.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.stride-installed
SYSSTAMP := $(VENV)/.stride-sysdeps
DEBS := libosmesa6 libgl1 libegl1 clang libclang-rt-14-dev ffmpeg

.PHONY: setup sysdeps demo test lint typecheck pytest bench generated clean

setup: $(STAMP) $(SYSSTAMP)

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev,bench]'
	@touch $@

$(SYSSTAMP): $(STAMP) Makefile
	@bash tools/sysdeps.sh $(DEBS)
	@touch $@

demo: setup
	$(PY) -m stride.demo

lint: setup
	$(VENV)/bin/ruff check stride dsl compiler runtime tests benchmarks examples

typecheck: setup
	@bash tools/typecheck.sh $(VENV)

pytest: setup
	$(VENV)/bin/pytest -q

test: lint typecheck pytest

bench: setup
	$(PY) -m benchmarks.run

generated: setup
	$(PY) -m stride.generate

clean:
	rm -rf $(VENV) .typecheck build dist *.egg-info .pytest_cache .mypy_cache
