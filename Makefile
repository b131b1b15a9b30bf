# Two commands: `make demo` (the main job) and `make test` (the tests). Both set up .venv.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
STAMP := $(VENV)/.installed
EXTRAS := robot,yaml,measures,dev

.PHONY: demo test lint typecheck pytest bench venv clean

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip
	$(PIP) install --quiet -c constraints.txt -e ".[$(EXTRAS)]"
	touch $(STAMP)

venv: $(STAMP)

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

typecheck: $(STAMP)
	$(VENV)/bin/mypy genome firmware tests bench

pytest: $(STAMP)
	$(VENV)/bin/pytest -n 2

test: lint typecheck pytest

demo: $(STAMP)
	$(PY) -m genome.demo --out demo-out

bench: $(STAMP)
	$(PY) bench/genome_bench.py
	$(PY) bench/brains_bench.py

clean:
	rm -rf $(VENV) demo-out .mypy_cache .pytest_cache .ruff_cache
