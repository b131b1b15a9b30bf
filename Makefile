# Two commands: `make demo` (the main job) and `make test` (the tests). Both set up .venv.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
STAMP := $(VENV)/.installed
EXTRAS := robot,yaml,arena,production,sim,dev
# The dashboard test drives Debian's chromium (installed once, only if missing).
CHROMIUM := /usr/bin/chromium
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: demo genome-demo test lint typecheck pytest bench venv clean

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
	$(VENV)/bin/mypy genome firmware arena hardware production sim tests bench

$(CHROMIUM):
	$(SUDO) apt-get update
	DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y chromium

# The production test slices an STL with Debian's slic3r (installed once, only if missing).
SLIC3R := /usr/bin/slic3r
$(SLIC3R):
	$(SUDO) apt-get update
	DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y --no-install-recommends slic3r

pytest: $(STAMP) $(CHROMIUM) $(SLIC3R)
	$(VENV)/bin/pytest -n 2

test: lint typecheck pytest

# The whole life cycle in the twin (python -m sim life): see README.md.
demo: $(STAMP)
	$(PY) -m sim life --out demo-out

genome-demo: $(STAMP)
	$(PY) -m genome.demo --out genome-demo-out

bench: $(STAMP)
	$(PY) bench/genome_bench.py
	$(PY) bench/brains_bench.py
	$(PY) bench/production_bench.py

clean:
	rm -rf $(VENV) demo-out genome-demo-out .mypy_cache .pytest_cache .ruff_cache
