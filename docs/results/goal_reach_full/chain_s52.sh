#!/bin/bash
# Session 52: memory.reach_steps=2 against the preset at three more seeds (3-5) on session 50's base, which the
# checkout kept (runs/dev_h2_base): seeds 0-2 gave +2.4 ± 1.5 SPL points over seeds (paired +2.4 ± 1.7), inside
# two standard errors, so neither adopted nor dropped. Interleaved so that a cut-off chain still leaves pairs. Own
# and wrong-goal evaluations and training rows into s50/ as in chain_s50.sh. Run with PYTHONPATH at a frozen
# worktree of 446c346 (the commit session 51 ran the base and every arm on).
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # BASE, ES
D=docs/results/goal_reach_full/s50
source "${ARMS_LIB:-$(dirname "$0")/arms.sh}"  # arm(), ev()
[ -f $BASE ] || { echo "session 50's base is gone: run chain_s50.sh"; exit 1; }
for s in 3 4 5; do arm s50_preset_s$s --seed $s; arm s50_steps2_s$s --seed $s --set memory.reach_steps=2; done
echo "$(date +%T) chain finished (PYTHONPATH=$PYTHONPATH)"
