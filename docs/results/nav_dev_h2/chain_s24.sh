#!/bin/bash
# Session 24: two levers left from session 23, Ours-dense under the paper's protocol on development house 2, three
# run seeds each, on session 23's base, against the preset's three seeds there (h2_dense, h2_dense_s1, h2_dense_s2:
# 16.5, 17.3, 15.6 SPL on the same 100 goals).
#   g95: the navigation stage discounts at 0.95 (ppo.navigate_gamma; the paper's 0.99 elsewhere): a reward 30 steps
#        later counts 0.21 instead of 0.74, so an early arrival is worth more than a late one.
#   ep8: twice the navigation stage's passes over each batch (ppo.navigate_epochs=8), more optimiser steps per step.
# Interleaved (a chain cut short still compares like with like). About 15 minutes a run.
# Sessions 25-26 (25 was cut off too; 26 ran it whole): session 24 was cut off with runs/ lost, so the base is
# rebuilt (about 35 minutes) and the preset's three seeds rerun on it as the control (dense, dense_s1, dense_s2);
# g95 first, ep8 after it when time allows.
source "$(dirname "$0")/chain_lib.sh"
base
for item in ${RUNS:-dense g95 dense_s1 g95_s1 dense_s2 g95_s2 ep8 ep8_s1 ep8_s2}; do
  case $item in
    dense) nav dense ;;
    dense_s1) nav dense_s1 --seed 1 ;;
    dense_s2) nav dense_s2 --seed 2 ;;
    g95) nav g95 --set ppo.navigate_gamma=0.95 ;;
    g95_s1) nav g95_s1 --seed 1 --set ppo.navigate_gamma=0.95 ;;
    g95_s2) nav g95_s2 --seed 2 --set ppo.navigate_gamma=0.95 ;;
    ep8) nav ep8 --set ppo.navigate_epochs=8 ;;
    ep8_s1) nav ep8_s1 --seed 1 --set ppo.navigate_epochs=8 ;;
    ep8_s2) nav ep8_s2 --seed 2 --set ppo.navigate_epochs=8 ;;
  esac
done
echo "$(date +%T) chain finished"
