#!/bin/bash
# Session 46, fourth part: session 45's g10 and g100 settings fine-tuned from gcbc1 (chain_s46b.sh's cloning of the
# views' inverse dynamics, k = 1: 93.5% held-out accuracy with the goal view, 26.9% with another's), side by side
# after chain_s46c.sh, each judged with its own goal views and wrong ones on goals 1-10 (20 trials). Run with
# PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; entrance(), judge()
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s46
while pgrep -f chain_s46c.sh > /dev/null; do sleep 20; done
G10="--set stages.navigate_rewards=oracle_goal --set stages.train_goals=1,2,3,4,5,6,7,8,9,10"
PRE="--set stages.nav_init=checkpoint"
BASE=runs/h2_gcbc1/checkpoints/final.pt
one g10id $G10 $PRE & one g100id --set stages.navigate_rewards=oracle_goal $PRE & wait
judge g10id 1-10 20
judge g100id 1-10 20
echo "$(date +%T) chain finished"
