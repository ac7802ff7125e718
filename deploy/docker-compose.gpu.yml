# The GPU variant, layered on the main file: the learner (R training, PPO) on one NVIDIA GPU.
#
#     docker compose -f deploy/docker-compose.yml -f deploy/docker-compose.gpu.yml up --build
#
# Needs the NVIDIA Container Toolkit on the host. The learner's image is the CUDA build of the same pinned torch
# (TORCH_INDEX: pick the CUDA version the host's driver supports) with libegl1 for the EGL renderer; the learner is
# started with --device cuda, so a container that sees no GPU stops with a message instead of training on the CPU.
# Actors on GPU hosts may render with EGL too: SET="env.renderer=egl" (for the whole run: the renderers shade
# differently) and ACTOR_DEVICE=cuda for their inference.
services:
  learner:
    image: ${SELFNAV_GPU_IMAGE:-selfnav:gpu}
    build:
      context: ..
      dockerfile: deploy/Dockerfile
      args:
        TORCH_INDEX: ${TORCH_INDEX:-https://download.pytorch.org/whl/cu128}
        EXTRA_DEBS: libegl1
    environment:
      NVIDIA_DRIVER_CAPABILITIES: compute,utility,graphics
    command: ["learner", "--preset", "${PRESET:-cpu}", "--house", "${HOUSE:-0}", "--run", "${RUN:-compose}",
              "--out", "/runs/${RUN:-compose}", "--listen", "none", "--connect", "tcp/router:7447", "--resume",
              "--device", "cuda", "--no-progress", "--auth", "/auth/auth.txt",
              "--rerun", "${DASHBOARD_URL:-rerun+http://dashboard:9876/proxy}"]
    deploy:
      resources:
        reservations:
          devices:
            - driver: nvidia
              count: 1
              capabilities: [gpu]
