# The router topology as containers: a Zenoh router, one learner, N actors, a Rerun web viewer.
#
#     selfnav auth new deploy/auth.txt                   # once: the run's credentials (git ignores the file)
#     docker compose -f deploy/docker-compose.yml up     # or podman-compose (make compose-test does, here)
#
# Settings come from the environment or deploy/.env (copy deploy/.env.example): PRESET, HOUSE, RUN, ACTORS, ...
# The run folder is RUNS_DIR/RUN on the host (default ../runs/compose); the learner resumes from it when its
# container restarts. The dashboard is http://127.0.0.1:9090/?url=rerun%2Bhttp://127.0.0.1:9876/proxy
# Every port is published on 127.0.0.1 only: widen ROUTER_BIND deliberately for actors on other machines.
x-common: &common
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  image: ${SELFNAV_IMAGE:-selfnav:latest}
  environment:
    OMP_NUM_THREADS: "1"
    SELFNAV_SET: "${SET:- }"  # config overrides, e.g. SET="stages.explore_updates=50" (a blank default: podman-compose 1.0 needs one)
  volumes:
    - ${AUTH_FILE:-./auth.txt}:/auth/auth.txt:ro

services:
  router:
    <<: *common
    command: ["router", "--listen", "tcp/0.0.0.0:7447", "--auth", "/auth/auth.txt"]
    ports:
      - "${ROUTER_BIND:-127.0.0.1}:${ROUTER_PORT:-7447}:7447"
    restart: on-failure

  learner:
    <<: *common
    depends_on: [router, dashboard]
    command: ["learner", "--preset", "${PRESET:-cpu}", "--house", "${HOUSE:-0}", "--run", "${RUN:-compose}",
              "--out", "/runs/${RUN:-compose}", "--listen", "none", "--connect", "tcp/router:7447", "--resume",
              "--device", "${LEARNER_DEVICE:-auto}", "--no-progress", "--auth", "/auth/auth.txt",
              "--threads", "${LEARNER_THREADS:-2}", "--ppo-threads", "${LEARNER_PPO_THREADS:-2}",
              "--rerun", "${DASHBOARD_URL:-rerun+http://dashboard:9876/proxy}"]
    volumes:
      - ${AUTH_FILE:-./auth.txt}:/auth/auth.txt:ro
      - ${RUNS_DIR:-../runs}:/runs
    restart: on-failure

  actor:
    <<: *common
    depends_on: [router, learner]
    command: ["actor", "--preset", "${PRESET:-cpu}", "--house", "${HOUSE:-0}", "--run", "${RUN:-compose}",
              "--id", "auto", "--seed", "auto", "--device", "${ACTOR_DEVICE:-cpu}", "--connect", "tcp/router:7447",
              "--zenoh-mode", "client", "--auth", "/auth/auth.txt"]
    deploy:
      replicas: ${ACTORS:-2}
    restart: on-failure

  dashboard:
    <<: *common
    entrypoint: ["rerun"]
    command: ["--serve-web", "--bind", "0.0.0.0", "--port", "9876", "--web-viewer-port", "9090"]
    ports:
      - "127.0.0.1:${DASHBOARD_PORT:-9090}:9090"
      - "127.0.0.1:${DASHBOARD_GRPC_PORT:-9876}:9876"
    restart: on-failure
