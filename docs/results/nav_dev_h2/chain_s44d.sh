#!/bin/bash
# Session 44, fourth part: the wrong-goal control on session 14's g10 setting (the supervised baseline from the
# entrance trained on goals 1-10 only, where session 14 saw the goal add +4.7 SPL), on chain_s44.sh's base and eval set.
cd /work/main
source .venv/bin/activate
export OMP_NUM_THREADS=1
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s44
SUP="--set stages.navigate_policy=ff --set stages.nav_goals=evalset --set stages.nav_respawn=true --set stages.nav_explore_steps=0 --set stages.navigate_rewards=oracle_goal"
[ -f runs/h2_g10c/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out runs/h2_g10c --init-from $BASE --init-stage navigate --actors 1 --threads 1 --no-progress $SUP --set stages.train_goals=1,2,3,4,5,6,7,8,9,10 > runs/h2_g10c.log 2>&1
echo "$(date +%T) g10c trained"
T="python docs/results/nav_dev_h2/entrance_trials.py runs/h2_g10c --goals 1-10 --trials 20 --eval-set $ES"
$T --json $D/g10c_1-10.json > /dev/null 2>&1 & $T --wrong-goals --json $D/g10c_1-10_wrong.json > /dev/null 2>&1 & wait
echo "$(date +%T) chain finished"
