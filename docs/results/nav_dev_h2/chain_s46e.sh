#!/bin/bash
# Session 46, fifth part: the loop-erased cloning itself, before any PPO update (gcbcle20, chain_s46c.sh), judged with
# its own goal views and wrong ones on goals 1-10 (10 trials), after chain_s46d.sh: does the start that arrives more
# often in training (0.75 true arrivals per episode over g10le's first 10 updates, against 0.28-0.38 for g10c) walk
# better on its own? Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # entrance(), judge()
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s46
while pgrep -f chain_s46d.sh > /dev/null; do sleep 20; done
judge gcbcle20 1-10 10
echo "$(date +%T) chain finished"
