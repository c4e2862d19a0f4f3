# aero-opt: two commands on a fresh Debian machine: `make run` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: install openfoam run test test-fast clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

# OpenFOAM (Debian's v1912 package), the CFD referee: installed with apt when missing and we are root;
# otherwise one line says the command to run, and `make run` still runs the surrogate part of the study.
openfoam:
	@if command -v checkMesh >/dev/null 2>&1; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing OpenFOAM (Debian package 'openfoam')"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq openfoam >/dev/null; \
	else echo "OpenFOAM is missing: run 'sudo apt-get install -y openfoam' for the CFD verification"; fi

# Main job on the shipped defaults: the flagship study (NACA 0012, Mach 0.85, bounding constraint) with the
# shipped auto-decoder and GCNN, verified by OpenFOAM before and after (without OpenFOAM: surrogate only).
run: $(STAMP) openfoam
	@if command -v checkMesh >/dev/null 2>&1; then \
	    $(VENV)/bin/aero-opt run studies/naca0012-bounding.yaml --force; \
	else $(VENV)/bin/aero-opt run studies/naca0012-bounding.yaml --force --no-verify; fi

# The whole suite, slow tests included (what CI runs).
test: $(STAMP)
	$(PY) -m pytest -q

# Without the slow tests.
test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

clean:
	rm -rf runs .pytest_cache
