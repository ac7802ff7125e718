#!/bin/bash
# Session 52, after chain_s52.sh: memory.reach_steps=2 against the preset on house 14, which nobody had used for
# anything. The base as on house 2 (R and exploration by the cpu preset, navigate_updates 0; its eval set and
# Random's figure on it), then the preset and reach_steps 2 from it, paired by seed, seeds 0, 1, 2 in turn, each with
# its own and wrong goal views; JSON into h14/ as table.py reads them (the run folders runs/h14_h14_<arm>_s<seed>).
# Run with PYTHONPATH at a frozen worktree of 446c346, like the house-2 arms.
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # cd, venv, OMP_NUM_THREADS
HOUSE=14
BASE=runs/h14_base/checkpoints/final.pt
ES=runs/h14_base/evalset.npz
D=docs/results/goal_reach_full/h14
source "${ARMS_LIB:-$(dirname "$0")/arms.sh}"  # arm(), ev()
[ -f $BASE ] || selfnav train --preset cpu --house 14 --out runs/h14_base --set stages.navigate_updates=0 \
  --no-progress > runs/h14_base.log 2>&1
[ -f runs/h14_base/eval_random.json ] || selfnav eval runs/h14_base --random --json > runs/h14_base.random.log 2>&1
cp runs/h14_base/eval_random.json $D/base_random.json && echo "$(date +%T) base done"
for s in 0 1 2; do arm h14_preset_s$s --seed $s; arm h14_steps2_s$s --seed $s --set memory.reach_steps=2; done
echo "$(date +%T) chain finished (PYTHONPATH=$PYTHONPATH)"
