#!/bin/bash
# Session 54: the 120-degree camera on untouched house 14, after house 2 (../fov_h2/: 16.6 ± 0.8 SPL over seeds
# 0-2 against the 90-degree preset's 14.2 ± 1.0 over six, another base). A base as session 52's house-14 base
# (R and exploration by the cpu preset, navigate_updates 0, seed 0) at 120 degrees, Random on its eval set, then
# Ours' navigation stage from it at seeds 0, 1, 2 in turn with own and wrong goal views, read against the
# 90-degree preset's seeds 0-4 on runs/h14_base (../goal_reach_full/h14/). Run with PYTHONPATH at a frozen worktree
# of the render fix (e7dd11f).
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # cd, venv, OMP_NUM_THREADS
HOUSE=14
B=runs/h14_fov120_base
D=docs/results/fov_h14/fov14  # ../goal_reach_full/table.py reads fov14/fov14_<arm>_s<seed>.json
FOV="--set env.hfov_deg=120"
mkdir -p $D
[ -f $B/checkpoints/final.pt ] || selfnav train --preset cpu --house $HOUSE --out $B --set stages.navigate_updates=0 \
  $FOV --no-progress > $B.log 2>&1
[ -f $B/eval_random.json ] || selfnav eval $B --random --json > $B.random.log 2>&1
cp $B/eval_random.json $D/base_random.json && echo "$(date +%T) base done"
BASE=$B/checkpoints/final.pt
ES=$B/evalset.npz
source "${ARMS_LIB:-$(dirname "$0")/../goal_reach_full/arms.sh}"  # arm(), ev()
for s in 0 1 2; do arm fov14_120_s$s --seed $s $FOV; done
echo "$(date +%T) chain finished (PYTHONPATH=$PYTHONPATH)"
