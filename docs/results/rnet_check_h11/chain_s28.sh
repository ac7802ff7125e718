#!/bin/bash
# Session 28: R of 12 epochs against the preset's 9 on a house nobody tuned on (house 11, the check house of
# ../repro_g95/), same walks (seed 0) for both. On development house 3 (../rnet_dev_h2/, last section) 12 epochs
# gave 0.890 on fresh walks (97.0% of the label ceiling) against 0.885 at 9: within the pair sampling error. The
# deciding reproduction (houses 9-10) has R at 96.0% of its ceiling against issue 12's 97%. Alone on the cores:
# about 15-20 min per R and 1-2 min per evaluation. Run from a frozen worktree (bash reads a script as it goes).
source "$(dirname "$0")/../rnet_dev_h2/rnet_lib.sh"
for item in ${RUNS:-h11_e12 h11_e9}; do
  case $item in
    h11_e12) r rnet_h11_e12 11 --set rnet.epochs=12 ;;
    h11_e9) r rnet_h11_e9 11 --set rnet.epochs=9 ;;   # the preset's value, stated so a preset change cannot move it
  esac
done
echo "$(date +%T) chain finished"
