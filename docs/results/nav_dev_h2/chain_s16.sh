#!/bin/bash
# Prepared in session 16, not yet run: the navigation policy attends to its own last 16 views beside the SMB
# (policy.recent_views=16), Ours-dense under the paper's protocol on development house 2, the same base and eval set
# as sessions 12-15, three run seeds, beside three seeds of the current preset (seed 0 of which is session 12's
# h2_dense, 19.1 SPL). Two actors, as chain_s13.sh. About 14 minutes a run (training and the 100-goal evaluation).
source "$(dirname "$0")/chain_lib.sh"
for item in ${RUNS:-rv16 dense_s1 rv16_s1 dense_s2 rv16_s2}; do
  case $item in
    rv16) nav rv16 --set policy.recent_views=16 ;;
    rv16_s1) nav rv16_s1 --seed 1 --set policy.recent_views=16 ;;
    rv16_s2) nav rv16_s2 --seed 2 --set policy.recent_views=16 ;;
    dense_s1) nav dense_s1 --seed 1 ;;
    dense_s2) nav dense_s2 --seed 2 ;;
  esac
done
echo "$(date +%T) chain finished"
