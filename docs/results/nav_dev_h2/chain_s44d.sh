#!/bin/bash
# Session 44, fourth part: the wrong-goal control on session 14's g10 setting (the supervised baseline from the
# entrance trained on goals 1-10 only, where session 14 saw the goal add +4.7 SPL), on chain_s44.sh's base and eval set.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; judge()
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s44
one g10c --set stages.navigate_rewards=oracle_goal --set stages.train_goals=1,2,3,4,5,6,7,8,9,10
judge g10c 1-10 20
echo "$(date +%T) chain finished"
