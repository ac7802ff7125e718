#!/bin/bash
# Session 49, second part, after chain_s49.sh: the stricter arrival memory.tau_reach=0.9 on the same full-R base.
# On the preset navigator's own training-style paths (reach_rules/context_s48_s0.json, 100 goals) R > 0.9's first
# firing came within 1 m for 26% of goals and within 2 m for 57%, against 12% and 35% for eq. 6's R > 0.5. Seeds
# 0-2 (five did not fit the session) as chain_s49.sh's arms: train, then own and wrong-goal evaluations side by
# side. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # BASE, ES
source "${ARMS_LIB:-$(dirname "$0")/arms.sh}"  # arm(), ev(); D
for s in 0 1 2; do arm s49_tau9_s$s --seed $s --set memory.tau_reach=0.9; done
echo "$(date +%T) chain finished"
