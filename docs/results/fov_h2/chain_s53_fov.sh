#!/bin/bash
# Session 53: a wider camera, env.hfov_deg=120 against the 90 of every run so far, on development house 2. At 64x64
# a view spans 1.4 degrees a pixel; R's "reached" cannot tell 1 m from 3 m (../reach_k1/) and the navigators do
# not use their goal view (../goal_reach_full/). Does a view that shows more of the room change either? A base as
# session 50's (R and exploration by the cpu preset, navigate_updates 0, seed 0) at 120 degrees, R's `rnet eval`
# beside the 90-degree base's, Random on its eval set (the same goal positions: they depend on the house and the
# set's seed only), then Ours' navigation stage from it at seeds 0, 1, 2 in turn with own and wrong goal views.
# Run with PYTHONPATH at a frozen worktree of the commit that added env.hfov_deg.
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # cd, venv, OMP_NUM_THREADS
HOUSE=2
B=runs/h2_fov120_base
D=docs/results/fov_h2/fov  # ../goal_reach_full/table.py reads fov/fov_<arm>_s<seed>.json
FOV="--set env.hfov_deg=120"
mkdir -p $D
[ -f $B/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out $B --set stages.navigate_updates=0 \
  $FOV --no-progress > $B.log 2>&1
[ -f $B/eval_random.json ] || selfnav eval $B --random --json > $B.random.log 2>&1
cp $B/eval_random.json $D/base_random.json && echo "$(date +%T) base done"
[ -s $D/../rnet_eval_fov120.json ] || selfnav rnet eval $B --json --threads 1 \
  > $D/../rnet_eval_fov120.json 2>> $B.log &
[ -s $D/../rnet_eval_fov90.json ] || selfnav rnet eval runs/dev_h2_base --json --threads 1 \
  > $D/../rnet_eval_fov90.json 2>> $B.log &
wait
echo "$(date +%T) rnet evals done"
BASE=$B/checkpoints/final.pt
ES=$B/evalset.npz
source "${ARMS_LIB:-$(dirname "$0")/../goal_reach_full/arms.sh}"  # arm(), ev()
for s in 0 1 2; do arm fov_120_s$s --seed $s $FOV; done
echo "$(date +%T) chain finished (PYTHONPATH=$PYTHONPATH)"
