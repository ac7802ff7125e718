# A router topology on one host or many: `docker compose -f deploy/docker-compose.yml up --scale actor=4`.
# Runs land in ./runs on the host. Change PRESET / HOUSE below, or pass --set overrides in the commands.
# Every process authenticates with the credentials in deploy/auth.txt: make them first with
# `selfnav auth new deploy/auth.txt` (git ignores the file; copy the same file to every machine of the run).
x-common: &common
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  image: selfnav:latest
  environment:
    OMP_NUM_THREADS: "1"
  volumes:
    - ./auth.txt:/auth/auth.txt:ro

services:
  router:
    <<: *common
    command: ["router", "--listen", "tcp/0.0.0.0:7447", "--auth", "/auth/auth.txt"]
    ports:
      - "127.0.0.1:7447:7447"   # reachable from this host only; widen deliberately for other machines

  learner:
    <<: *common
    depends_on: [router]
    command: ["learner", "--preset", "cpu", "--house", "0", "--run", "compose", "--out", "/runs/compose",
              "--listen", "none", "--connect", "tcp/router:7447", "--resume", "--no-progress",
              "--auth", "/auth/auth.txt"]
    volumes:
      - ./auth.txt:/auth/auth.txt:ro
      - ../runs:/runs

  actor:
    <<: *common
    depends_on: [router, learner]
    command: ["actor", "--preset", "cpu", "--house", "0", "--run", "compose", "--id", "auto",
              "--connect", "tcp/router:7447", "--zenoh-mode", "client", "--auth", "/auth/auth.txt"]
    restart: on-failure
