#!/bin/bash
# Session 45, fourth part: the goal-count curve's low end, g3c (trained on goals 1-3 only), two seeds side by side,
# each judged on goals 1-3 (20 trials each) and on goals 4-10, which it never trained on (10 trials each), with its
# own goal views and with wrong ones. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; entrance(), judge()
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s45
mkdir -p $D
G3="--set stages.navigate_rewards=oracle_goal --set stages.train_goals=1,2,3"
one g3c $G3 & one g3c_s1 $G3 --seed 1 & wait
for r in g3c g3c_s1; do
  judge $r 1-3 20
  judge $r 4-10 10
done
echo "$(date +%T) chain finished"
