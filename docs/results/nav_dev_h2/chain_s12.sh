#!/bin/bash
# Supervised-baseline reward and advantage-scaling experiment on development house 2 (session 12).
cd /work/main
source .venv/bin/activate
export OMP_NUM_THREADS=1
BASE=runs/dev_h2_base/checkpoints/final.pt
ES=runs/dev_h2_base/evalset.npz
SUP="--set stages.navigate_policy=ff --set stages.nav_goals=evalset"
while [ ! -f $BASE ]; do sleep 20; done
[ -f runs/dev_h2_base/eval_random.json ] || selfnav eval runs/dev_h2_base --random --eval-set $ES --json > runs/h2_random.json 2> runs/h2_random.err
nav() {  # name, overrides...
  name=$1; shift
  [ -f runs/h2_$name/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out runs/h2_$name --init-from $BASE --init-stage navigate --no-progress "$@" > runs/h2_$name.log 2>&1
  [ -f runs/h2_$name/eval.json ] || selfnav eval runs/h2_$name --eval-set $ES --json > runs/h2_$name.eval.log 2>&1
  echo "$(date +%T) $name done"
}
for item in ${RUNS:-sup_paper sup_prog sup_run sup_prog_run}; do
  case $item in
    sup_paper) nav sup_paper $SUP --set stages.navigate_rewards=oracle_goal ;;
    sup_prog) nav sup_prog $SUP --set stages.navigate_rewards=oracle_goal,oracle_progress ;;
    sup_run) nav sup_run $SUP --set stages.navigate_rewards=oracle_goal --set ppo.adv_norm=running ;;
    sup_prog_run) nav sup_prog_run $SUP --set stages.navigate_rewards=oracle_goal,oracle_progress --set ppo.adv_norm=running ;;
    dense_run) nav dense_run --set ppo.adv_norm=running ;;
    dense) nav dense ;;
  esac
done
echo "$(date +%T) chain finished"
