#!/bin/bash
# Session 45: does goal use on session 14's g10 setting (supervised from the entrance, trained on goals 1-10 only,
# where session 44 saw own goal views beat wrong ones by +5.8 ± 3.2 SPL) hold for a second seed, and does
# policy.goal_reach add to it? Both trained side by side on chain_s44.sh's base, then each judged with its own goal
# views and with wrong ones on goals 1-10 (20 trials each). Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; entrance(), judge()
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s45
mkdir -p $D
G10="--set stages.navigate_rewards=oracle_goal --set stages.train_goals=1,2,3,4,5,6,7,8,9,10"
one g10c_s1 $G10 --seed 1 & one g10r $G10 --set policy.goal_reach=true & wait
judge g10c_s1 1-10 20
judge g10r 1-10 20
echo "$(date +%T) chain finished"
