#!/bin/bash
# Session 14: can PPO at the cpu navigation budget (50 updates) learn the simplest navigation task, one fixed goal,
# every trial from the entrance (stages.train_goals, stages.nav_respawn)? Development house 2, the supervised baseline
# (feed-forward, oracle reward), from session 12's base (R and explorer; the explorer is not used: no exploration
# phase). One actor and one learner thread. fix2 ran beside the deciding reproduction's SPTM (which it slowed
# several times); the others alone.
source "$(dirname "$0")/chain_lib.sh"
for item in ${RUNS:-fix2 g10 g100}; do
  case $item in
    fix2) one fix2 --set stages.train_goals=2 --set stages.navigate_rewards=oracle_goal ;;  # 8.1 m from the entrance
    fix1) one fix1 --set stages.train_goals=1 --set stages.navigate_rewards=oracle_goal ;;  # 5.2 m
    fix2p) one fix2p --set stages.train_goals=2 --set stages.navigate_rewards=oracle_goal,oracle_progress ;;
    g10) one g10 --set stages.train_goals=1,2,3,4,5,6,7,8,9,10 --set stages.navigate_rewards=oracle_goal ;;  # 6.7 m on average
    g100) one g100 --set stages.navigate_rewards=oracle_goal ;;  # all 100 goals, 6.9 m on average
  esac
done
echo "$(date +%T) chain finished"
