#!/bin/bash
# Session 53, after chain_s52_h14.sh: more seeds of the same pair on untouched house 14, the preset and
# memory.reach_steps=2 from the same base, paired by seed, seeds 3, 4, 5 in turn (as far as the session allows),
# each with its own and wrong goal views; JSON into h14/ as table.py reads them. Run with PYTHONPATH at a frozen
# worktree of 446c346 (the package code is 446c346's up to a docstring), like the earlier arms.
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # cd, venv, OMP_NUM_THREADS
HOUSE=14
BASE=runs/h14_base/checkpoints/final.pt
ES=runs/h14_base/evalset.npz
D=docs/results/goal_reach_full/h14
source "${ARMS_LIB:-$(dirname "$0")/arms.sh}"  # arm(), ev()
[ -f $BASE ] || { echo "no base at $BASE: run chain_s52_h14.sh first"; exit 1; }
for s in 3 4 5; do arm h14_preset_s$s --seed $s; arm h14_steps2_s$s --seed $s --set memory.reach_steps=2; done
echo "$(date +%T) chain finished (PYTHONPATH=$PYTHONPATH)"
