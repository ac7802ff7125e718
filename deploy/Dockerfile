# selfnav: one image for the learner, the actors and the router.
FROM python:3.11-slim
ENV PYTHONUNBUFFERED=1 OMP_NUM_THREADS=1
WORKDIR /app
# the CPU build of torch (a GPU host can swap in a CUDA build of the same version)
RUN pip install --no-cache-dir torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu
COPY pyproject.toml README.md ./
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
RUN pip install --no-cache-dir .
ENTRYPOINT ["selfnav"]
