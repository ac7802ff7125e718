#!/bin/bash
# Session 45, second part: how goal use depends on the number of training goals (g30c: goals 1-30, judged on goals
# 1-10 as g10c and g100c were), and whether g10c's use of its goal reaches goals it never trained on (goals 11-30,
# 10 trials each, own and wrong views), on chain_s44.sh's base and eval set. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s45
mkdir -p $D
T() { python docs/results/nav_dev_h2/entrance_trials.py runs/h2_$1 --eval-set $ES "${@:2}" > /dev/null 2>&1; }
one g30c --set stages.navigate_rewards=oracle_goal --set stages.train_goals=$(seq -s, 1 30) &
{ T g10c --goals 11-30 --trials 10 --json $D/g10c_11-30.json; T g10c --goals 11-30 --trials 10 --wrong-goals --json $D/g10c_11-30_wrong.json; } &
wait
T g30c --goals 1-10 --trials 20 --json $D/g30c_1-10.json & T g30c --goals 1-10 --trials 20 --wrong-goals --json $D/g30c_1-10_wrong.json & wait
echo "$(date +%T) chain finished"
