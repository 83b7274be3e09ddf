# clbl: `make demo` runs configs/demo.yaml (search the example shaders, quick budget)
# and writes out/demo/index.html;
# `make test` runs the test suite.  Both create or reuse .venv and install
# the system packages they need (see scripts/system-deps.sh).
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.clbl-installed

.PHONY: setup system-deps demo test bench clean

setup: system-deps $(STAMP)

system-deps:
	@bash scripts/system-deps.sh

$(STAMP): setup.cfg pyproject.toml
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	@touch $(STAMP)

demo: setup
	$(VENV)/bin/clbl run configs/demo.yaml -o out/demo

# one worker per core; a file's tests stay on one worker (the metamorphic corpus caches its
# renders per idiom within its file), the longest files first (tests/conftest.py LONGEST_FIRST;
# --no-loadscope-reorder needs pytest-xdist 3.8, setup.cfg)
test: setup
	$(PY) -m pytest -q -n auto --dist loadfile --no-loadscope-reorder

bench: setup
	$(PY) bench/render.py
	$(PY) bench/fuzz.py

clean:
	rm -rf out .pytest_cache .hypothesis
