#!/bin/bash
# Session 47, third part: chain_s47.sh's two navigation stages (Ours, the ff navigator, from the loop-erased cloning
# and from the base's CNN) again with run seed 2, side by side as before, each then evaluated by `selfnav eval`.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # evaluate(), ours_ff()
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s47
ours_ff s47cl_s2 runs/h2_gcbcle20/checkpoints/final.pt --seed 2 --set stages.nav_init=checkpoint & \
  ours_ff s47ff_s2 runs/arms_base_h2/checkpoints/final.pt --seed 2 & wait
echo "$(date +%T) chain finished"
