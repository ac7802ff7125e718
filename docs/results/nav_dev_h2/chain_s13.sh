#!/bin/bash
# Warm start of the navigation policy from the exploration policy (stages.nav_init=explore), development house 2
# (session 13). Same base and eval set as session 12 (chain_s12.sh).
source "$(dirname "$0")/chain_lib.sh"
WARM="--set stages.nav_init=explore"
for item in ${RUNS:-warm0 warm0_before warm1 warm_sparse0}; do
  case $item in
    warm0) nav warm0 $WARM --set stages.curve_every=50 ;;
    warm0_before)  # the warm-started policy before its first update: the explorer, given goals it ignores
      [ -f runs/h2_warm0/eval_curve_00000.json ] || selfnav eval runs/h2_warm0 --eval-set $ES --checkpoint runs/h2_warm0/checkpoints/curve_00000.pt --json > runs/h2_warm0_before.eval.log 2>&1
      echo "$(date +%T) warm0_before done" ;;
    warm1) nav warm1 $WARM --seed 1 ;;
    dense1) nav dense1 --seed 1 ;;
    warm_sparse0) nav warm_sparse0 $WARM --set stages.navigate_rewards=sparse_nav ;;
    sparse0) nav sparse0 --set stages.navigate_rewards=sparse_nav ;;
  esac
done
echo "$(date +%T) chain finished"
