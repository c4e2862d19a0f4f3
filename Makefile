# aero-opt: two commands on a fresh Debian machine: `make run` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: install run test test-fast clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

# Main job on the shipped defaults: the flagship study (NACA 0012, Mach 0.85, bounding constraint) with the
# shipped auto-decoder and GCNN, verified by OpenFOAM before and after (installed by .ci/run; without it
# the study stops with the install hint).
run: $(STAMP)
	$(VENV)/bin/aero-opt run studies/naca0012-bounding.yaml --force

# The whole suite, slow tests included (what CI runs).
test: $(STAMP)
	$(PY) -m pytest -q

# Without the slow tests.
test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

clean:
	rm -rf runs .pytest_cache
