# Two entry points for a fresh clone: `make demo` and `make test`. Every install step lives here or in pyproject.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp

.PHONY: demo test install clean bench lint mutation

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

# The main job end to end on the embedded default: a learner and 2 actors over Zenoh on loopback (no router, no
# Docker), the three stages on the `quick` preset, leaving the run folder runs/demo/ (replaced on each demo).
demo: $(STAMP)
	rm -rf runs/demo
	$(VENV)/bin/selfnav house show --seed 0 --out runs/demo/house
	$(VENV)/bin/selfnav train --preset quick --house 0 --actors 2 --out runs/demo/train

test: $(STAMP)
	OMP_NUM_THREADS=1 $(PY) -m pytest -q tests

# The import-linter contract alone (make test runs it too, in tests/test_layers.py).
lint: $(STAMP)
	$(PY) tests/layers.py

# Mutation testing of the pure modules ([tool.mutmut] in pyproject): about an hour on 2 cores; not part of make test.
# Writes docs/mutation.md (kill ratio per module, every survivor with its explanation); fails below 85% or with a
# survivor that tests/mutation_explained.json does not explain.
mutation: $(STAMP)
	$(PY) -m pip install -q -e '.[mutation]'
	rm -rf mutants
	OMP_NUM_THREADS=1 SELFNAV_FUZZ_EXAMPLES=200 $(VENV)/bin/mutmut run --max-children 2
	$(PY) tests/mutation_report.py --out docs/mutation.md

bench: $(STAMP)
	$(VENV)/bin/selfnav bench env --json

clean:
	rm -rf $(VENV) runs
