# selfnav: one image for the learner, the actors, the router and the dashboard (ENTRYPOINT selfnav).
#
# On a host that reaches Docker Hub and the PyTorch index, the defaults build it:
#     docker build -f deploy/Dockerfile -t selfnav:latest .
# Where no registry is reachable, `make image` builds a Debian base with debootstrap (deploy/base-image.sh), fills
# deploy/wheelhouse/ from the project's pins on the host, and builds this file with
#     --build-arg BASE=localhost/selfnav-base:bookworm --build-arg PIP_ARGS="--no-index --find-links /wheels"
# A GPU image: --build-arg TORCH_INDEX=https://download.pytorch.org/whl/cu128 (the CUDA build of the same pinned
# torch; pick the CUDA version the host's driver supports) and --build-arg EXTRA_DEBS=libegl1 for the EGL renderer.
ARG BASE=python:3.11-slim
FROM ${BASE}
ARG TORCH_INDEX=https://download.pytorch.org/whl/cpu
ARG PIP_ARGS="--extra-index-url ${TORCH_INDEX}"
ARG EXTRA_DEBS=""
ENV PYTHONUNBUFFERED=1 OMP_NUM_THREADS=1 PATH=/opt/selfnav/bin:$PATH
RUN if [ -n "$EXTRA_DEBS" ]; then apt-get update && apt-get install -y --no-install-recommends $EXTRA_DEBS \
        && rm -rf /var/lib/apt/lists/*; fi \
    && python3 -m venv /opt/selfnav
WORKDIR /app
COPY pyproject.toml README.md ./
# the dependencies first, in their own layer (a change to the sources does not reinstall torch); deploy/wheelhouse
# is empty on a connected host (pip then reads the indexes); it is mounted, not copied, so no wheel stays in a layer
RUN --mount=type=bind,source=deploy/wheelhouse,target=/wheels \
    pip install --no-cache-dir $PIP_ARGS torch==2.13.0 $(python3 -c "import tomllib; \
        print(' '.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']))")
# the folders that install as the one import name `selfnav` (pyproject.toml maps each to selfnav.<folder>)
COPY selfnav selfnav
COPY protocol protocol
COPY storage storage
COPY agent agent
COPY sim sim
COPY actors actors
COPY learner learner
COPY evaluation evaluation
COPY dashboards dashboards
COPY runtime runtime
RUN --mount=type=bind,source=deploy/wheelhouse,target=/wheels \
    pip install --no-cache-dir --no-deps $PIP_ARGS . && selfnav --help > /dev/null
ENTRYPOINT ["selfnav"]
