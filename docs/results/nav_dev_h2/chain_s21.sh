#!/bin/bash
# Prepared in session 21, not yet run: the two named levers left, Ours-dense under the paper's protocol on
# development house 2, three run seeds each, against the preset's three seeds (h2_dense, h2_dense_s1, h2_dense_s2:
# 19.1, 16.1, 9.6 SPL on the same 100 goals).
#   ep8: twice the navigation stage's passes over each batch (ppo.navigate_epochs=8), more optimiser steps per step.
#   b8: 2 actors x 4 envs, batches of 8 episodes, learner on 1 thread: 1.49x the exploration stage's steps/s
#       (../throughput_cpu_h2/, bench_stage_arms.py) and twice the episodes per update; its effect on learning is
#       what this measures.
# The base (R and exploration, about 35 minutes) and its eval set are made first when runs/ lost them; a new base is
# not session 12's, so the preset's own three seeds run again beside the levers (interleaved: a chain cut short
# still compares like with like). About 15 minutes a run.
source "$(dirname "$0")/chain_lib.sh"
base
B8="--threads 1 --set runtime.envs_per_actor=4 --set ppo.episodes_per_batch=8"
for item in ${RUNS:-dense ep8 b8 dense_s1 ep8_s1 b8_s1 dense_s2 ep8_s2 b8_s2}; do
  case $item in
    ep8) nav ep8 --set ppo.navigate_epochs=8 ;;
    ep8_s1) nav ep8_s1 --seed 1 --set ppo.navigate_epochs=8 ;;
    ep8_s2) nav ep8_s2 --seed 2 --set ppo.navigate_epochs=8 ;;
    b8) nav b8 $B8 ;;
    b8_s1) nav b8_s1 --seed 1 $B8 ;;
    b8_s2) nav b8_s2 --seed 2 $B8 ;;
    dense) nav dense ;;
    dense_s1) nav dense_s1 --seed 1 ;;
    dense_s2) nav dense_s2 --seed 2 ;;
  esac
done
echo "$(date +%T) chain finished"
