#!/bin/bash
# Session 46, seventh part: the explorer whose walks were cloned (the base's, held in gcbcle20's checkpoint), never
# shown the goal (entrance_trials.py --goal-blind), from the entrance on goals 1-10 and 11-30 (10 trials), beside
# each other after chain_s46f.sh: is the loop-erased cloning a better walker than its teacher? Run with PYTHONPATH at
# a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # entrance()
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s46
while pgrep -f chain_s46f.sh > /dev/null; do sleep 20; done
entrance gcbcle20 --goals 1-10 --trials 10 --goal-blind --json $D/explorer_1-10.json &
entrance gcbcle20 --goals 11-30 --trials 10 --goal-blind --json $D/explorer_11-30.json & wait
echo "$(date +%T) chain finished"
