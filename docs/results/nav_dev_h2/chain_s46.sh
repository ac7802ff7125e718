#!/bin/bash
# Session 46: goal-conditioned cloning of the explorer's walks (gcbc.py) as the navigation policy's start. Walks:
# 2 x 100 exploration episodes of chain_s44.sh's base's explorer (60k steps, half the exploration stage's). Two
# clonings side by side (horizons 15 and 40, 3000 steps). Both stayed at the commonest action's accuracy, so the
# chain was stopped there (its judging and fine-tuning moved to chain_s46b.sh, from another cloning). Run with
# PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic; entrance(), judge(), clone()
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s46
G=docs/results/nav_dev_h2/gcbc.py
mkdir -p $D
walks() { [ -f runs/gcbc_walks_h2_s$1.npz ] || python $G collect runs/arms_base_h2 --episodes 100 --seed $1 --out runs/gcbc_walks_h2_s$1.npz 2> runs/gcbc_walks_h2_s$1.log; }
walks 0 & walks 1 & wait; echo "$(date +%T) walks done"
clone gcbc15 --horizon 15 & clone gcbc40 --horizon 40 & wait
echo "$(date +%T) chain finished"
