#!/bin/bash
# Session 44, second part: policy.goal_reach under Ours-dense (the paper's protocol: 300 exploration steps, then
# goals from the SMB, R's sparse reward and eq. 7's dense one) on development house 2, seed 0, against the preset on
# the same base, trained side by side; each evaluated on the 100 goals with its own goal views and with wrong ones
# (selfnav eval --wrong-goals). The base: session 39's quick R (rnet.epochs=3, runs/arms_base_h2) and an explorer
# trained on it (runs/h2_s44_base). Run from a copy, with PYTHONPATH at a frozen worktree of the commit that added
# policy.goal_reach.
cd /work/main
source .venv/bin/activate
export OMP_NUM_THREADS=1
BASE=runs/h2_s44_base/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
[ -f $BASE ] || selfnav train --preset cpu --house 2 --out runs/h2_s44_base --init-from runs/arms_base_h2/checkpoints/final.pt \
  --init-stage explore --set stages.navigate_updates=0 --threads 1 --no-progress > runs/h2_s44_base.log 2>&1
nav() {  # name, overrides...: trains runs/h2_<name> (two actors, one learner thread) unless done
  name=$1; shift
  [ -f runs/h2_$name/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out runs/h2_$name --init-from $BASE --init-stage navigate --threads 1 --no-progress "$@" > runs/h2_$name.log 2>&1
  echo "$(date +%T) $name trained"
}
ev() {  # name, flags...: evaluates runs/h2_<name> on the 100 goals
  name=$1; shift
  selfnav eval runs/h2_$name --eval-set $ES --threads 1 --json "$@" > runs/h2_$name.eval$1.log 2>&1
  echo "$(date +%T) $name evaluated $*"
}
nav s44_dense & nav s44_reach --set policy.goal_reach=true & wait
ev s44_dense & ev s44_reach & wait
ev s44_dense --wrong-goals & ev s44_reach --wrong-goals & wait
echo "$(date +%T) chain finished"
