#!/bin/bash
# Session 46, third part: cloning with loop-erased relabelling (gcbc.py --relabel loop_erased: the label is the first
# action of the walk from x_t to the goal view with its loops erased, k its erased length up to 20, growing from 1
# over the first half), alone on two threads, on chain_s46.sh's walks; then session 45's g10 and g100 settings
# fine-tuned from it (stages.nav_init=checkpoint), side by side, each judged with its own goal views and wrong ones
# on goals 1-10 (20 trials). Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; entrance(), judge(), clone()
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s46
mkdir -p $D
OMP_NUM_THREADS=2 clone gcbcle20 --relabel loop_erased --horizon 20 --curriculum || exit 1
G10="--set stages.navigate_rewards=oracle_goal --set stages.train_goals=1,2,3,4,5,6,7,8,9,10"
PRE="--set stages.nav_init=checkpoint"
P=runs/h2_gcbcle20/checkpoints/final.pt
BASE=$P one g10le $G10 $PRE & BASE=$P one g100le --set stages.navigate_rewards=oracle_goal $PRE & wait
judge g10le 1-10 20
judge g100le 1-10 20
echo "$(date +%T) chain finished"
