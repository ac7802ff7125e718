#!/bin/bash
# Session 45, fifth part: a third seed of g10c and a second of g10r (chain_s45.sh), trained side by side, then each
# judged on goals 1-10 with its own goal views and with wrong ones. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; entrance(), judge()
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s45
G10="--set stages.navigate_rewards=oracle_goal --set stages.train_goals=1,2,3,4,5,6,7,8,9,10"
one g10c_s2 $G10 --seed 2 & one g10r_s1 $G10 --set policy.goal_reach=true --seed 1 & wait
judge g10c_s2 1-10 20
judge g10r_s1 1-10 20
echo "$(date +%T) chain finished"
