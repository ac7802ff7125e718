#!/bin/bash
# Session 45, fourth part: the goal-count curve's low end, g3c (trained on goals 1-3 only), two seeds side by side,
# each judged on goals 1-3 (20 trials each) and on goals 4-10, which it never trained on (10 trials each), with its
# own goal views and with wrong ones. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s45
mkdir -p $D
T() { python docs/results/nav_dev_h2/entrance_trials.py runs/h2_$1 --eval-set $ES "${@:2}" > /dev/null 2>&1; }
G3="--set stages.navigate_rewards=oracle_goal --set stages.train_goals=1,2,3"
one g3c $G3 & one g3c_s1 $G3 --seed 1 & wait
for r in g3c g3c_s1; do
  T $r --goals 1-3 --trials 20 --json $D/${r}_1-3.json & T $r --goals 1-3 --trials 20 --wrong-goals --json $D/${r}_1-3_wrong.json & wait
  T $r --goals 4-10 --trials 10 --json $D/${r}_4-10.json & T $r --goals 4-10 --trials 10 --wrong-goals --json $D/${r}_4-10_wrong.json & wait
done
echo "$(date +%T) chain finished"
