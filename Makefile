# aero-opt: two commands on a fresh Debian machine: `make run` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
OUT    ?= runs/template-default

.PHONY: install run test test-fast clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

# Main job on the shipped defaults: build the default template mesh (every export and its picture), then
# encode the Clark Y from 100 surface points with the shipped auto-decoder into a full CFD mesh.
run: $(STAMP)
	$(VENV)/bin/aero-opt template default --out $(OUT)
	$(VENV)/bin/aero-opt encode uiuc:clarky --points 100 --out runs/encode-clarky

# The whole suite, slow tests included (what CI runs).
test: $(STAMP)
	$(PY) -m pytest -q

# Without the slow tests.
test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

clean:
	rm -rf runs .pytest_cache
