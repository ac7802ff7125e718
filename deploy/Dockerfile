# selfnav: one image for the learner, the actors and the router.
FROM python:3.11-slim
ENV PYTHONUNBUFFERED=1 OMP_NUM_THREADS=1
WORKDIR /app
# the CPU build of torch (a GPU host can swap in a CUDA build of the same version)
RUN pip install --no-cache-dir torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu
COPY pyproject.toml README.md ./
COPY actors actors
COPY agent agent
COPY learner learner
COPY protocol protocol
COPY deploy deploy
COPY dashboards dashboards
COPY evaluation evaluation
RUN pip install --no-cache-dir .
ENTRYPOINT ["selfnav"]
