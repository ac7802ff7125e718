#!/bin/bash
# Session 45, third part: second seeds of g30c and g100c (chain_s45b.sh, chain_s44.sh), so that the goal-use curve
# over the number of training goals (10, 30, 100) has two seeds at each point. Trained side by side, then each
# judged on goals 1-10 with its own goal views and with wrong ones. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; entrance(), judge()
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s45
mkdir -p $D
one g30c_s1 --set stages.navigate_rewards=oracle_goal --set stages.train_goals=$(seq -s, 1 30) --seed 1 &
one g100c_s1 --set stages.navigate_rewards=oracle_goal --seed 1 & wait
judge g30c_s1 1-10 20
judge g100c_s1 1-10 20
echo "$(date +%T) chain finished"
