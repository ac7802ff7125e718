"""The learner's core: stage 1 (`rnet`: frame pairs of random walks, R's loss and training; `rnet_job`: stage 1
alone, in one process), PPO (`ppo`: GAE and the clipped losses as pure functions, the update), and the stage logic
(`core`: walks and whole-episode batches, policy-lag masking, checkpoints). No transport here."""
