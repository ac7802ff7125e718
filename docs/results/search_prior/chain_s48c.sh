#!/bin/bash
# Session 48: the split of the budget between the stages. An explorer trained 300 updates instead of 100, on the
# session's house-2 base's R (`--init-stage explore` keeps R and starts a fresh explorer), seed 0; it is judged
# goal-blind under `selfnav eval`'s protocol (agent seeds 0-2), and Ours-dense's 50-update navigation stage is
# trained from it (seed 0; a second seed did not fit the session) and evaluated. Then the session's 50-update navigators from the 100-update explorer,
# shown wrong goal views. Each evaluation's JSON goes to s48/. Run with PYTHONPATH at a frozen worktree, after
# chain_s48b.sh.
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # BASE, ES
D=docs/results/search_prior/s48
mkdir -p $D
E=runs/h2_s48_e300
ev() {  # run, output name, eval flags...
  selfnav eval $1 --eval-set $ES --threads 1 --json "${@:3}" > $D/$2.json 2>> runs/s48c.eval.log
}
[ -f $E/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out $E --init-from $BASE --init-stage explore \
  --no-progress --seed 0 --set stages.explore_updates=300 --set stages.navigate_updates=0 > $E.log 2>&1
echo "$(date +%T) explorer trained"
ev $E e300_blind_a0 --goal-blind --seed 0 & ev $E e300_blind_a1 --goal-blind --seed 1 & wait
ev $E e300_blind_a2 --goal-blind --seed 2 & ev runs/h2_s48_s0 u50_s0_wrong --wrong-goals & wait
echo "$(date +%T) explorer judged"
R=runs/h2_s48_e300nav_s0
[ -f $R/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out $R --init-from $E/checkpoints/final.pt \
  --init-stage navigate --no-progress --seed 0 > $R.log 2>&1
ev $R e300nav_s0 & ev runs/h2_s48_s1 u50_s1_wrong --wrong-goals & wait
echo "$(date +%T) e300nav_s0 done"
ev runs/h2_s48_s2 u50_s2_wrong --wrong-goals
echo "$(date +%T) chain finished"
