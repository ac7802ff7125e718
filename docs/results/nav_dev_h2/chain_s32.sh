#!/bin/bash
# Session 32: training goals drawn from any view of the episode's own walk, stages.nav_goals=walked (the agent's
# record of every step's view, x_0 on, not only the novel views that entered the SMB; a goal is a view it does not
# stand at, R(x_t, v) < tau, and its dense reward heads for the entry R localises the view at), under Ours-dense on
# development house 2, three run seeds, against the preset's three seeds on the same base. Session 31's runs/ did not
# reach session 32, so the base is rebuilt (about 35 minutes) and the preset's three seeds rerun on it as the control
# (dense, dense_s1, dense_s2). Run from a copy (bash reads a script as it goes), with PYTHONPATH at a frozen worktree
# of the commit that added stages.nav_goals=walked.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"
base
WALK="--set stages.nav_goals=walked"
for item in ${RUNS:-dense walk dense_s1 walk_s1 dense_s2 walk_s2}; do
  case $item in
    dense) nav dense ;;
    dense_s1) nav dense_s1 --seed 1 ;;
    dense_s2) nav dense_s2 --seed 2 ;;
    walk) nav walk $WALK ;;
    walk_s1) nav walk_s1 --seed 1 $WALK ;;
    walk_s2) nav walk_s2 --seed 2 $WALK ;;
  esac
done
echo "$(date +%T) chain finished"
