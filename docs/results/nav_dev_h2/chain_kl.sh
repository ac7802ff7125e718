#!/bin/bash
# Prepared in session 15 (kl01 was run in session 27, on session 26's base, by chain_s27.sh with the same arguments
# and three seeds: README.md, last section; kl1 is not run): the navigation policy started as the explorer
# (stages.nav_init=explore) and held near it by ppo.explorer_kl_coef, Ours-dense under the paper's protocol on
# development house 2, the same base and eval set as sessions 12-13 (chain_s13.sh: warm0 is the same run with the
# penalty off, 13.7 SPL; the explorer itself, goal ignored, 15.0). Two actors, as chain_s13.sh.
source "$(dirname "$0")/chain_lib.sh"
WARM="--set stages.nav_init=explore"
for item in ${RUNS:-kl01 kl1}; do
  case $item in
    kl01) nav kl01 $WARM --set ppo.explorer_kl_coef=0.1 ;;
    kl1) nav kl1 $WARM --set ppo.explorer_kl_coef=1 ;;
  esac
done
echo "$(date +%T) chain finished"
