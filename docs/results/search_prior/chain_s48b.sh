#!/bin/bash
# Session 48: Ours-dense's navigation stage at ten times the preset's updates (500 against 50), from the session's
# house-2 base, seed 0, two actors, a snapshot every 100 updates; then each snapshot under `selfnav eval`'s protocol
# with its own goal views and with wrong ones, two evaluations at a time (one thread each). Run with PYTHONPATH at a
# frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # BASE, ES
R=runs/h2_s48_u500_s0
[ -f $R/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out $R --init-from $BASE --init-stage navigate \
  --no-progress --seed 0 --set stages.navigate_updates=500 --set stages.curve_every=100 > $R.log 2>&1
echo "$(date +%T) trained"
for c in $R/checkpoints/curve_*.pt; do
  selfnav eval $R --eval-set $ES --threads 1 --json --checkpoint $c > /dev/null 2>> $R.eval.log &
  selfnav eval $R --eval-set $ES --threads 1 --json --checkpoint $c --wrong-goals > /dev/null 2>> $R.eval.log &
  wait
  echo "$(date +%T) $c evaluated"
done
echo "$(date +%T) chain finished"
