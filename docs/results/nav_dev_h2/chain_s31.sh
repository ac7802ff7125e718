#!/bin/bash
# Session 31: an auxiliary loss on the navigation policy, ppo.distance_coef=1 (a head on the policy's last features
# predicts each step's memory-graph distance from x_t's localisation to the goal's entry, log(1 + min(l, 20)) by a
# Huber loss: a dense, self-supervised signal every step for the weights that compare view, goal and memory), under
# Ours-dense on development house 2, three run seeds, against the preset's three seeds on the same base (session 26's:
# h2_dense, h2_dense_s1, h2_dense_s2, 10.3 / 15.4 / 13.1 SPL on the same 100 goals). Run from a copy (bash reads a
# script as it goes), with PYTHONPATH at a frozen worktree of the commit that added ppo.distance_coef.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"
base
AUX="--set ppo.distance_coef=1"
for item in ${RUNS:-dist dist_s1 dist_s2}; do
  case $item in
    dist) nav dist $AUX ;;
    dist_s1) nav dist_s1 --seed 1 $AUX ;;
    dist_s2) nav dist_s2 --seed 2 $AUX ;;
  esac
done
echo "$(date +%T) chain finished"
