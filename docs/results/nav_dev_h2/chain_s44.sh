#!/bin/bash
# Session 44: does R's own agreement of the view with the goal (policy.goal_reach) make a navigator use its goal?
# Session 14's diagnostic on development house 2: the supervised baseline (feed-forward, the oracle reward of 10
# within 1 m), every trial from the entrance (stages.nav_respawn), trained on all 100 eval-set goals, 50 updates, one
# actor and one learner thread; the control (g100c) and goal_reach (g100r) trained side by side. The base is session
# 39's quick R (rnet.epochs=3, runs/arms_base_h2; the explorer is not used: no exploration phase). Then trials from the
# entrance on goals 1-10 (20 each) and 11-30 (10 each), each with its own goal views and with wrong ones
# (--wrong-goals), and Random's. Run from a copy, with PYTHONPATH at a frozen worktree of the commit that added
# policy.goal_reach.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # one(): session 14's supervised diagnostic
BASE=runs/arms_base_h2/checkpoints/final.pt
ES=runs/h2_s44_evalset.npz
OUT=docs/results/nav_dev_h2/s44
mkdir -p $OUT
[ -f $ES ] || python -c "
from selfnav.evaluation.run_eval import eval_env, get_eval_set
from selfnav.evaluation.agents import run_house
from selfnav.agent.config import preset
h = run_house('runs/arms_base_h2'); get_eval_set('$ES', eval_env(h, preset('cpu')), h, 100)"
OG="--set stages.navigate_rewards=oracle_goal"
trials() {  # json name, args...
  f=$OUT/$1.json; shift
  [ -f $f ] || python docs/results/nav_dev_h2/entrance_trials.py "$@" --eval-set $ES --json $f > $f.log 2>&1
  echo "$(date +%T) $f"
}
one g100c $OG & one g100r $OG --set policy.goal_reach=true & wait
for r in g100c g100r; do
  trials ${r}_1-10 runs/h2_$r --goals 1-10 --trials 20 & trials ${r}_1-10_wrong runs/h2_$r --goals 1-10 --trials 20 --wrong-goals & wait
  trials ${r}_11-30 runs/h2_$r --goals 11-30 --trials 10 & trials ${r}_11-30_wrong runs/h2_$r --goals 11-30 --trials 10 --wrong-goals & wait
done
trials random_1-10 runs/h2_g100c --goals 1-10 --trials 20 --random & trials random_11-30 runs/h2_g100c --goals 11-30 --trials 10 --random & wait
echo "$(date +%T) chain finished"
