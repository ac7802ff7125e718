#!/bin/bash
# Session 15: does a self-supervised hindsight loss (ppo.hindsight_coef: the policy learns to take the action it
# took toward a view it went on to see) make the navigation policy use its goal? The same setting as session 14's
# diagnostic (chain_s14.sh: the supervised baseline, oracle reward, no exploration phase, respawn, 50 updates from
# session 12's base on development house 2, one actor and one learner thread), with the loss on.
source "$(dirname "$0")/chain_lib.sh"
SUP="$SUP --set stages.navigate_rewards=oracle_goal"
trials() {  # name: session 14's trials from the entrance
  for g in ${TRIALS:-1-10:20 11-30:10}; do  # goals:trials per goal
    set -- ${g/:/ }
    [ -f docs/results/nav_dev_h2/s15/${name}_$1.json ] || python docs/results/nav_dev_h2/entrance_trials.py runs/h2_$name --eval-set runs/dev_h2_base/evalset.npz --goals $1 --trials $2 --json docs/results/nav_dev_h2/s15/${name}_$1.json
  done
}
mkdir -p docs/results/nav_dev_h2/s15
for item in ${RUNS:-g100h g10h}; do
  case $item in
    g100h) one g100h --set ppo.hindsight_coef=1 ;;  # all 100 goals, horizon 30
    g10h) one g10h --set stages.train_goals=1,2,3,4,5,6,7,8,9,10 --set ppo.hindsight_coef=1 ;;
    g100h5) one g100h5 --set ppo.hindsight_coef=1 --set ppo.hindsight_horizon=5 ;;
    g100g) one g100g --set policy.see_g=true ;;  # the control of g100hg: g features, no hindsight
    g100hg) one g100hg --set policy.see_g=true --set ppo.hindsight_coef=1 ;;
  esac
  name=$item; trials
done
echo "$(date +%T) chain finished"
