#!/bin/bash
# Session 44, third part: seed 1 of both Ours-dense arms of chain_s44b.sh, on its base and eval set (own goal views only).
cd /work/main
source .venv/bin/activate
export OMP_NUM_THREADS=1
BASE=runs/h2_s44_base/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
nav() { name=$1; shift
  [ -f runs/h2_$name/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out runs/h2_$name --init-from $BASE --init-stage navigate --threads 1 --no-progress "$@" > runs/h2_$name.log 2>&1
  echo "$(date +%T) $name trained"; }
ev() { name=$1; shift
  selfnav eval runs/h2_$name --eval-set $ES --threads 1 --json "$@" > runs/h2_$name.eval$1.log 2>&1
  echo "$(date +%T) $name evaluated $*"; }
nav s44_dense_s1 --seed 1 & nav s44_reach_s1 --seed 1 --set policy.goal_reach=true & wait
ev s44_dense_s1 & ev s44_reach_s1 & wait
echo "$(date +%T) chain finished"
