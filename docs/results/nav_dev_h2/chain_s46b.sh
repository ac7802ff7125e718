#!/bin/bash
# Session 46, second part: cloning at short horizons, where the explorer's action still says something about the
# goal view (chain_s46.sh's clonings at 15 and 40 learnt nothing): gcbc1 (k = 1, the views' inverse dynamics) and
# gcbc5c (k up to 5, growing from 1 over the first half), side by side on chain_s46.sh's walks; then session 45's g10
# and g100 settings fine-tuned from gcbc5c (stages.nav_init=checkpoint), side by side, each judged with its own goal
# views and wrong ones on goals 1-10 (20 trials). Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; entrance(), judge(), clone()
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s46
mkdir -p $D
clone gcbc1 --horizon 1 & clone gcbc5c --horizon 5 --curriculum & wait
G10="--set stages.navigate_rewards=oracle_goal --set stages.train_goals=1,2,3,4,5,6,7,8,9,10"
PRE="--set stages.nav_init=checkpoint"
P5=runs/h2_gcbc5c/checkpoints/final.pt
BASE=$P5 one g10p5 $G10 $PRE & BASE=$P5 one g100p5 --set stages.navigate_rewards=oracle_goal $PRE & wait
judge g10p5 1-10 20
judge g100p5 1-10 20
echo "$(date +%T) chain finished"
