#!/bin/bash
# Session 50: two stricter arrivals against the preset, paired by seed on one base: memory.reach_steps=2 (R > 0.5
# on two steps running) and memory.tau_reach=0.9 (R > 0.9). Offline on the preset's own paths (../reach_rules/,
# session 49) both first fired within 2 m of the goal for 55-57% of goals against 35% for eq. 6, and caught 62% and
# 40% of the true arrivals against 72%. The checkout came without runs/ (session 48's base and every session-49 run
# folder were lost), so the base is trained again (chain_lib's base(): R and exploration on house 2, its eval set
# and Random's figure) and the preset again beside reach_steps at each seed, interleaved so that a cut-off chain
# still leaves pairs; tau 0.9 last (the host ran at about half speed, and tau 0.9 was trained once before). Own and
# wrong-goal evaluations as in chain_s49.sh, their JSON to s50/. Run with PYTHONPATH at a frozen worktree of 446c346
# (session 51 ran the base and every arm on it; its reach_steps defaults to eq. 6, so its base is 11b5a6e's).
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # BASE, ES, base()
D=docs/results/goal_reach_full/s50
source "${ARMS_LIB:-$(dirname "$0")/arms.sh}"  # arm(), ev()
base && echo "$(date +%T) base done"
cp runs/dev_h2_base/eval_random.json $D/base_random.json
for s in 0 1 2; do arm s50_preset_s$s --seed $s; arm s50_steps2_s$s --seed $s --set memory.reach_steps=2; done
for s in 0 1 2; do arm s50_tau9_s$s --seed $s --set memory.tau_reach=0.9; done
echo "$(date +%T) chain finished"
