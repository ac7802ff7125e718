#!/bin/bash
# Session 47, second and third parts: chain_s47.sh's two navigation stages (Ours, the ff navigator, from the
# loop-erased cloning and from the base's CNN) again with run seed $1 (1, then 2), side by side as before, each then
# evaluated by `selfnav eval`. Run with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # evaluate(), ours_ff()
S=${1:?usage: chain_s47b.sh SEED}
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s47
ours_ff s47cl_s$S runs/h2_gcbcle20/checkpoints/final.pt --seed $S --set stages.nav_init=checkpoint & \
  ours_ff s47ff_s$S runs/arms_base_h2/checkpoints/final.pt --seed $S & wait
echo "$(date +%T) chain finished"
