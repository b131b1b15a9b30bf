# Two commands: `make demo` (the main job) and `make test` (the tests). Both set up .venv.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
STAMP := $(VENV)/.installed
EXTRAS := robot,yaml,arena,production,sim,mujoco,results,gym,dev,cluster
# The dashboard test drives Debian's chromium (installed once, only if missing).
CHROMIUM := /usr/bin/chromium
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: demo demo-fast docs-check docs-update genome-demo studies-ci test test-stress lint typecheck pytest bench venv revolve2-venv clean hardware hardware-generate kicad9 kicad-install

$(STAMP): pyproject.toml constraints.txt Makefile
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

# The hat PCB test runs KiCad 9's ERC/DRC (kicad-cli from Debian bookworm-backports, once).
KICAD_CLI := /usr/bin/kicad-cli
BACKPORTS := /etc/apt/sources.list.d/bookworm-backports.list
define install_kicad
	echo 'deb http://deb.debian.org/debian bookworm-backports main' | $(SUDO) tee $(BACKPORTS) >/dev/null
	$(SUDO) apt-get update
	DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y --no-install-recommends -t bookworm-backports kicad
endef
$(KICAD_CLI):
	$(install_kicad)

# install.sh is tried in a throw-away Debian bookworm root (tests/firmware/test_install.py):
# debootstrap installed once, only if missing, and the root built once into /var/cache/tol
# (about 2.5 min; the test rebuilds it itself when tests/firmware/pi_root.py's packages change).
DEBOOTSTRAP := /usr/sbin/debootstrap
$(DEBOOTSTRAP):
	$(SUDO) apt-get update
	DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y --no-install-recommends debootstrap
PI_ROOT := /var/cache/tol/pi-root-bookworm-$(shell dpkg --print-architecture 2>/dev/null || echo amd64)/.tol-root
$(PI_ROOT): | $(STAMP) $(DEBOOTSTRAP)
	$(SUDO) $(PY) -m tests.firmware.pi_root

# Revolve2 1.2.4 pins numpy below 2, so it has its own venv (genome/formats/revolve2/venv.py:
# under ~/.cache, made once; the Revolve2 interchange, its tests and bench/revolve2_compare.py).
revolve2-venv: $(STAMP)
	$(PY) -m genome revolve2 setup

# Fixed test order here; `make test-stress` also runs random orders (pytest-randomly).
pytest: $(STAMP) $(CHROMIUM) $(SLIC3R) $(KICAD_CLI) $(PI_ROOT) revolve2-venv
	$(VENV)/bin/pytest -n 2 -p no:randomly

test: lint typecheck pytest

# The suite while busy loops keep every core busy, alternating fixed and random test order
# (RUNS=3 by default, about 6-8 min each on 2 cores); prints which runs passed.
RUNS ?= 3
test-stress: $(STAMP) $(CHROMIUM) $(SLIC3R) $(KICAD_CLI) $(PI_ROOT) revolve2-venv
	$(PY) -m tests.stress --runs $(RUNS)

# The life cycle in the twin (python -m sim life), see README.md: overhead camera frames
# through the arena's ArUco pipeline, seed 2, the parents starting about 1 m from the LEDs
# (from the far start 10 of 10 seeds make a child within the hour: sim/README.md). README.md quotes
# its figures: `make docs-check` re-runs it and compares, `make docs-update` rewrites them.
demo: $(STAMP)
	$(PY) -m sim life --seed 2 --start near --out demo-out

docs-check: $(STAMP)
	$(PY) -m sim.demo_figures --check

docs-update: $(STAMP)
	$(PY) -m sim.demo_figures --write

# The same life with ground-truth tracking instead of the camera (faster; other learning paths).
demo-fast: $(STAMP)
	$(PY) -m sim life --fast --seed 2 --start near --out demo-fast-out

# The five thesis studies at ci scale (2 min on a quiet 2-core machine); results in study-ci/.
studies-ci: $(STAMP)
	$(PY) -m sim study rlpower --scale ci --out study-ci/rlpower
	$(PY) -m sim study online-offline --scale ci --out study-ci/online-offline
	$(PY) -m sim study directed --scale ci --out study-ci/directed
	$(PY) -m sim study swap --scale ci --out study-ci/swap
	$(PY) -m sim study lamarck --scale ci --out study-ci/lamarck

genome-demo: $(STAMP)
	$(PY) -m genome.demo --out genome-demo-out

bench: $(STAMP)
	$(PY) bench/genome_bench.py
	$(PY) bench/brains_bench.py
	$(PY) bench/production_bench.py

clean:
	rm -rf $(VENV) demo-out demo-fast-out genome-demo-out .mypy_cache .pytest_cache .ruff_cache

# The robot hat (hardware/hat-pcb): ERC + DRC with zero errors, then fabrication outputs in fab/.
HAT := hardware/hat-pcb
HAT_SCH := $(HAT)/robot-hat.kicad_sch
HAT_PCB := $(HAT)/robot-hat.kicad_pcb
HAT_FAB := $(HAT)/fab
kicad9:
	@kicad-cli version 2>/dev/null | grep -q '^9\.' || $(MAKE) --no-print-directory kicad-install

kicad-install:
	$(install_kicad)

hardware: kicad9
	mkdir -p $(HAT_FAB)
	kicad-cli sch erc --severity-error --exit-code-violations -o $(HAT_FAB)/erc.rpt $(HAT_SCH)
	kicad-cli pcb drc --severity-error --exit-code-violations --schematic-parity -o $(HAT_FAB)/drc.rpt $(HAT_PCB)
	kicad-cli pcb export gerbers -l F.Cu,B.Cu,F.Paste,F.SilkS,B.SilkS,F.Mask,B.Mask,Edge.Cuts -o $(HAT_FAB)/gerbers/ $(HAT_PCB)
	kicad-cli pcb export drill --format excellon --generate-map --map-format gerberx2 -o $(HAT_FAB)/gerbers/ $(HAT_PCB)
	kicad-cli sch export bom --fields 'Reference,Value,Footprint,Note,$${QUANTITY}' \
		--labels 'Refs,Value,Footprint,Note,Qty' --group-by 'Value,Footprint' -o $(HAT_FAB)/bom.csv $(HAT_SCH)
	kicad-cli pcb export pos --format csv --units mm --side front -o $(HAT_FAB)/positions.csv $(HAT_PCB)
	kicad-cli sch export pdf -o $(HAT_FAB)/robot-hat-schematic.pdf $(HAT_SCH)
	kicad-cli pcb render --side top --quality basic -w 1600 -h 1400 -o $(HAT_FAB)/robot-hat-top.png $(HAT_PCB)
	kicad-cli pcb render --side bottom --quality basic -w 1600 -h 1400 -o $(HAT_FAB)/robot-hat-bottom.png $(HAT_PCB)
	$(PYTHON) -m zipfile -c $(HAT_FAB)/robot-hat-gerbers.zip $(HAT_FAB)/gerbers/
	@echo "fabrication files in $(HAT_FAB)/"

# Regenerate the hat's KiCad files from hardware/hat (deterministic; routing takes a minute or two).
hardware-generate: $(STAMP) kicad9
	$(PY) $(HAT)/generate.py
