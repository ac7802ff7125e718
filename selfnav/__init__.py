"""selfnav: learning to visually navigate generated PyBullet houses without any supervision (Mezghani et al., ECCV
2020), distributed over Zenoh.

The packages, from the bottom up (each imports only from those below it; `lint-imports` checks it in `make test`):

    protocol    the wire contract: message schemas, codec and validation, key expressions, transports
    storage     atomic file writes (checkpoints, reports, eval sets)
    agent       what actors run and the learner trains: config, nets (R = f(g, g), policy CNN, SMB Transformer),
                the Scene Memory Buffer with novelty and the memory graph, rewards, one batched agent step
    sim         the simulator: generated houses, the PyBullet world, geometry (geodesics, coverage), the
                Gymnasium env `selfnav/House-v0`, random walks, eval-set goals
    actors      the actor process's core: envs in lockstep, the agent step, every reward source, chunks out
    learner     stage 1 (R on random-walk pairs), PPO, stage logic (explore, navigate), checkpoints
    evaluation  the goal-switching protocol, SPL / success / coverage, the baselines (Random, SPTM, ...), reports
    dashboards  Rerun (live and recorded) and MCAP recordings of the wire
    runtime     workers (where transport meets the cores), debug and distributed runtimes, launcher,
                `reproduce`, benchmarks
    cli         `selfnav`: parses and calls
"""
