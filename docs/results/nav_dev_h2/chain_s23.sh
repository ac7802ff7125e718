#!/bin/bash
# Session 23: the path-efficiency lever that docs/results/smb_goals/ points to, on development house 2. Ours-dense's
# navigator learns to reach its goals but walks 3.5-6.5x the shortest path; eq. 7 (memory.dense_rule=minima) pays
# new minima of the graph distance only, so a detour costs nothing but time. prog: memory.dense_rule=progress pays
# the signed l_{t-1} - l_t (a step away costs what a step back pays). A per-step cost was not tried: with a fixed
# navigation phase and goals that switch on arrival it adds the same constant to every policy's return.
# Three run seeds a side, interleaved with the preset's own (a chain cut short still compares like with like), from
# one base (R and exploration, about 35 minutes; built first when runs/ lost it). About 15 minutes a run.
source "$(dirname "$0")/chain_lib.sh"
base
P="--set memory.dense_rule=progress"
for item in ${RUNS:-dense prog dense_s1 prog_s1 dense_s2 prog_s2}; do
  case $item in
    dense) nav dense ;;
    dense_s1) nav dense_s1 --seed 1 ;;
    dense_s2) nav dense_s2 --seed 2 ;;
    prog) nav prog $P ;;
    prog_s1) nav prog_s1 --seed 1 $P ;;
    prog_s2) nav prog_s2 --seed 2 $P ;;
  esac
done
echo "$(date +%T) chain finished"
