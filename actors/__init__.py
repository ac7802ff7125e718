"""The actor process's core (`core.py`): several simulated envs in lockstep, one batched agent step for all of
them, every reward source of the paper and its baselines, and the protocol messages they produce (random walks in
stage 1, trajectories in stages 2 and 3). No transport here: `runtime.workers` connects it."""
