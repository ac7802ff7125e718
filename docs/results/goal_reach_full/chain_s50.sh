#!/bin/bash
# Session 50: the stricter arrival memory.tau_reach=0.9 against the preset, paired by seed on one base. The checkout
# came without runs/ (session 48's base and every session-49 run folder were lost), so the base is trained again
# (chain_lib's base(): R and exploration on house 2, its eval set and Random's figure) and the preset is trained
# again beside tau 0.9 at each seed, interleaved so that a cut-off chain still leaves pairs. Own and wrong-goal
# evaluations as in chain_s49.sh, their JSON to s50/. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # BASE, ES, base()
D=docs/results/goal_reach_full/s50
source "${ARMS_LIB:-$(dirname "$0")/arms.sh}"  # arm(), ev()
base && echo "$(date +%T) base done"
cp runs/dev_h2_base/eval_random.json $D/base_random.json
for s in 0 1 2; do arm s50_preset_s$s --seed $s; arm s50_tau9_s$s --seed $s --set memory.tau_reach=0.9; done
echo "$(date +%T) chain finished"
