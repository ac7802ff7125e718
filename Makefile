# Two entry points for a fresh clone: `make demo` and `make test`. Every install step lives here or in pyproject.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp

.PHONY: demo test install clean bench lint mutation wheelhouse base-image image compose-test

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

# The browser test (tests/test_browser.py) needs Debian's chromium and chromium-driver: installed here when
# missing and this is a root shell with apt; otherwise that test skips, saying why. The 15 slowest tests are listed
# at the end: the whole suite must stay under 15 minutes on CI (2 cores). It runs in one process: two pytest-xdist
# workers (each file whole on one) took 765.8 s against 827.7 s here on the same host (session 41), 1.08x, the
# tests that start learners and actors running 2-5x slower beside each other, which brings their deadlines closer.
test: $(STAMP)
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || \
		{ [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null && \
		  apt-get install -y -q chromium chromium-driver >/dev/null 2>&1; } || \
		echo "chromium not installed: tests/test_browser.py will skip"
	OMP_NUM_THREADS=1 $(PY) -m pytest -q --durations=15 tests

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

# Containers (deploy/README.md). ENGINE is podman by default (docker works where its engine runs); podman reads
# deploy/podman/containers.conf (runc, lower ulimits). `make image` builds selfnav:latest with no image registry:
# a debootstrap base (deploy/base-image.sh, root needed) and the project's pinned wheels from the host.
ENGINE ?= podman
IMAGE ?= selfnav:latest
BASE_IMAGE ?= localhost/selfnav-base:bookworm
export CONTAINERS_CONF ?= $(CURDIR)/deploy/podman/containers.conf
WHEELS := deploy/wheelhouse/.filled

$(WHEELS): pyproject.toml $(STAMP)
	$(PY) -m pip wheel -q -w deploy/wheelhouse torch==2.13.0 .
	rm -f deploy/wheelhouse/selfnav-*.whl
	touch $(WHEELS)

wheelhouse: $(WHEELS)

base-image:
	deploy/base-image.sh $(BASE_IMAGE) $(ENGINE)

image: $(WHEELS) base-image
	$(ENGINE) build -f deploy/Dockerfile -t $(IMAGE) --build-arg BASE=$(BASE_IMAGE) \
		--build-arg PIP_ARGS="--no-index --find-links /wheels" .

# The compose topology run as containers (router, learner, 2 actors, dashboard; tiny preset): minutes, not part of
# `make test` (which skips tests/test_compose.py unless SELFNAV_COMPOSE_TEST=1).
compose-test: image
	SELFNAV_COMPOSE_TEST=1 IMAGE=$(IMAGE) ENGINE=$(ENGINE) $(PY) -m pytest -q -s tests/test_compose.py

bench: $(STAMP)
	$(VENV)/bin/selfnav bench env --json

clean:
	rm -rf $(VENV) runs
