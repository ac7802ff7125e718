#!/bin/bash
# Session 30: the navigation policy heads for waypoints, policy.waypoint_ahead=1 (shown the view of the SMB entry one
# memory-graph edge along the shortest path from its localisation to the goal's entry, in training and at evaluation,
# as SPTM's waypoints; the rewards still measure the goal), under Ours-dense on development house 2, three run seeds,
# against the preset's three seeds on the same base (session 26's: h2_dense, h2_dense_s1, h2_dense_s2, 10.3 / 15.4 /
# 13.1 SPL on the same 100 goals). Ten levers found that 50 updates teach a route through the house and barely the use
# of a goal anywhere in it; a waypoint is a goal a few metres ahead. Run from a copy (bash reads a script as it goes),
# with PYTHONPATH at a frozen worktree of 12a549c.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"
base
WP="--set policy.waypoint_ahead=1"
for item in ${RUNS:-wp wp_s1 wp_s2}; do
  case $item in
    wp) nav wp $WP ;;
    wp_s1) nav wp_s1 --seed 1 $WP ;;
    wp_s2) nav wp_s2 --seed 2 $WP ;;
  esac
done
echo "$(date +%T) chain finished"
