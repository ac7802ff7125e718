#!/bin/bash
# Session 46, sixth part: the loop-erased cloning itself (gcbcle20) on goals 11-30 (10 trials, own goal views and wrong
# ones), after chain_s46e.sh found +6.1 ± 4.0 SPL from its own views on goals 1-10: more goals for the paired
# difference (it trained on no eval goal, so every goal is new to it). Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # entrance(), judge()
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s46
judge gcbcle20 11-30 10
echo "$(date +%T) chain finished"
