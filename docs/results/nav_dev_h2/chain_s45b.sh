#!/bin/bash
# Session 45, second part: how goal use depends on the number of training goals (g30c: goals 1-30, judged on goals
# 1-10 as g10c and g100c were), and whether g10c's use of its goal reaches goals it never trained on (goals 11-30,
# 10 trials each, own and wrong views), on chain_s44.sh's base and eval set. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; entrance(), judge()
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s45
mkdir -p $D
one g30c --set stages.navigate_rewards=oracle_goal --set stages.train_goals=$(seq -s, 1 30) &
{ entrance g10c --goals 11-30 --trials 10 --json $D/g10c_11-30.json; entrance g10c --goals 11-30 --trials 10 --wrong-goals --json $D/g10c_11-30_wrong.json; } &
wait
judge g30c 1-10 20
echo "$(date +%T) chain finished"
