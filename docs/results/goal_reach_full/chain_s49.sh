#!/bin/bash
# Session 49: R's own agreement of the view with the goal as a navigator input (policy.goal_reach) on a full R, the
# preset's (12 epochs, cosine rate), where session 44 had only a quick R of 3 epochs. Base and eval set: session 48's
# house-2 base (runs/dev_h2_base). Ours-dense's navigation stage with goal_reach, seeds 0-4 (two actors each, one run
# at a time), each evaluated by `selfnav eval`'s protocol with its own and with wrong goal views (the two
# evaluations side by side, one thread each); the preset's seeds 3-4 added to session 48's 0-2 the same way. Each
# evaluation's JSON goes to s49/. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # BASE, ES
source "${ARMS_LIB:-$(dirname "$0")/arms.sh}"  # arm(), ev(); D
for s in 0 1 2; do arm s49_reach_s$s --seed $s --set policy.goal_reach=true; done
for s in 3 4; do arm s49_reach_s$s --seed $s --set policy.goal_reach=true; arm s49_preset_s$s --seed $s; done
echo "$(date +%T) chain finished"
