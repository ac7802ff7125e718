#!/bin/bash
# Prepared in session 18: twice the navigation stage's passes over each batch (ppo.navigate_epochs=8 against the
# shared 4), Ours-dense under the paper's protocol on development house 2, the same base and eval set as sessions
# 12-17, three run seeds, against the preset's three seeds (h2_dense, h2_dense_s1, h2_dense_s2: 19.1, 16.1, 9.6).
# More optimiser steps per collected step is one of issue 12's named levers. About 15 minutes a run.
source "$(dirname "$0")/chain_lib.sh"
for item in ${RUNS:-ep8 ep8_s1 ep8_s2}; do
  case $item in
    ep8) nav ep8 --set ppo.navigate_epochs=8 ;;
    ep8_s1) nav ep8_s1 --seed 1 --set ppo.navigate_epochs=8 ;;
    ep8_s2) nav ep8_s2 --seed 2 --set ppo.navigate_epochs=8 ;;
    ep16) nav ep16 --set ppo.navigate_epochs=16 ;;
  esac
done
echo "$(date +%T) chain finished"
