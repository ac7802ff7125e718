#!/bin/bash
# Session 27: three levers on session 26's base (its control: the preset's three seeds h2_dense, h2_dense_s1,
# h2_dense_s2, 10.3 / 15.4 / 13.1 SPL on the same 100 goals; g95 there: 14.2 / 14.5 / 13.1), three run seeds each,
# interleaved so a chain cut short still compares like with like. About 15 minutes a run.
#   blind: the base's explorer navigating goal-blind (eval --goal-blind), the reference for kl01.
#   g90:   the navigation stage discounts at 0.90 (ppo.navigate_gamma), one step past g95, the one lever that
#          shortened the successes' paths: a reward 30 steps later counts 0.04.
#   kl01:  the navigator started as the explorer and held near it, KL(pi_nav || pi_explore) at weight 0.1
#          (ppo.explorer_kl_coef; chain_kl.sh prepared it in session 15).
#   h5:    the hindsight loss at weight 1 over the next 5 steps (ppo.hindsight_horizon=5), a local goal a few steps
#          ahead instead of session 15's 30.
source "$(dirname "$0")/chain_lib.sh"
[ -f runs/dev_h2_base/eval_goal_blind.json ] || selfnav eval runs/dev_h2_base --goal-blind --eval-set $ES --json \
  > runs/dev_h2_base.goal_blind.log 2>&1
echo "$(date +%T) blind done"
KL="--set stages.nav_init=explore --set ppo.explorer_kl_coef=0.1"
H5="--set ppo.hindsight_coef=1 --set ppo.hindsight_horizon=5"
for item in ${RUNS:-g90 kl01 h5 g90_s1 kl01_s1 h5_s1 g90_s2 kl01_s2 h5_s2}; do
  case $item in
    g90) nav g90 --set ppo.navigate_gamma=0.9 ;;
    g90_s1) nav g90_s1 --seed 1 --set ppo.navigate_gamma=0.9 ;;
    g90_s2) nav g90_s2 --seed 2 --set ppo.navigate_gamma=0.9 ;;
    kl01) nav kl01 $KL ;;
    kl01_s1) nav kl01_s1 --seed 1 $KL ;;
    kl01_s2) nav kl01_s2 --seed 2 $KL ;;
    h5) nav h5 $H5 ;;
    h5_s1) nav h5_s1 --seed 1 $H5 ;;
    h5_s2) nav h5_s2 --seed 2 $H5 ;;
  esac
done
echo "$(date +%T) chain finished"
