# A router topology on one host or many: `docker compose -f deploy/docker-compose.yml up --scale actor=4`.
# Runs land in ./runs on the host. Change PRESET / HOUSE below, or pass --set overrides in the commands.
x-common: &common
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  image: selfnav:latest
  environment:
    OMP_NUM_THREADS: "1"

services:
  router:
    <<: *common
    command: ["router", "--listen", "tcp/0.0.0.0:7447"]
    ports:
      - "127.0.0.1:7447:7447"   # reachable from this host only; widen deliberately for other machines

  learner:
    <<: *common
    depends_on: [router]
    command: ["learner", "--preset", "cpu", "--house", "0", "--run", "compose", "--out", "/runs/compose",
              "--listen", "none", "--connect", "tcp/router:7447", "--resume", "--no-progress"]
    volumes:
      - ../runs:/runs

  actor:
    <<: *common
    depends_on: [router, learner]
    command: ["actor", "--preset", "cpu", "--house", "0", "--run", "compose", "--id", "auto",
              "--connect", "tcp/router:7447", "--zenoh-mode", "client"]
    restart: on-failure
