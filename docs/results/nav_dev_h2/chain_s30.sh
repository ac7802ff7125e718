#!/bin/bash
# Session 30: the navigation policy heads for waypoints, policy.waypoint_ahead=1 (shown the view of the SMB entry one
# memory-graph edge along the shortest path from its localisation to the goal's entry, in training and at evaluation,
# as SPTM's waypoints; the rewards still measure the goal), under Ours-dense on development house 2, three run seeds,
# against the preset's three seeds on the same base (session 26's: h2_dense, h2_dense_s1, h2_dense_s2, 10.3 / 15.4 /
# 13.1 SPL on the same 100 goals). Ten levers found that 50 updates teach a route through the house and barely the use
# of a goal anywhere in it; a waypoint is a goal a few metres ahead. Run from a copy (bash reads a script as it goes),
# with PYTHONPATH at a frozen worktree of 12a549c.
# Second chain, RUNS="x_evals x1000 x1000_s1 x1000_s2": the paper's exploration phase of 1000 steps before each
# navigation episode (stages.nav_explore_steps=1000; the cpu preset's 300 cover about a third of the house, and at
# evaluation the SMB held an entry within 2 m of the goal for 43% of the goals). x_evals scores Random and the
# preset's three control policies after 1000 exploration steps (explore_len.py, same goals); x1000 trains Ours-dense
# with 1000 (its eval, from its config, explores 1000 too).
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"
base
WP="--set policy.waypoint_ahead=1"
for item in ${RUNS:-wp wp_s1 wp_s2}; do
  case $item in
    wp) nav wp $WP ;;
    wp_s1) nav wp_s1 --seed 1 $WP ;;
    wp_s2) nav wp_s2 --seed 2 $WP ;;
    x_evals) for r in dev_h2_base h2_dense h2_dense_s1 h2_dense_s2; do
        flag=$([ $r = dev_h2_base ] && echo --random)
        [ -f runs/$r/eval${flag:+_random}_x1000.json ] ||
          python docs/results/nav_dev_h2/explore_len.py runs/$r $ES 1000 $flag 2>> runs/chain_s30_x_evals.err
      done ;;
    x1000) nav x1000 --set stages.nav_explore_steps=1000 ;;
    x1000_s1) nav x1000_s1 --seed 1 --set stages.nav_explore_steps=1000 ;;
    x1000_s2) nav x1000_s2 --seed 2 --set stages.nav_explore_steps=1000 ;;
  esac
done
echo "$(date +%T) chain finished"
