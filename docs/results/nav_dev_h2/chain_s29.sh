#!/bin/bash
# Session 29: the navigation policies see their view's agreement with the goal, policy.goal_compare=true
# ([CNN(x_t) * CNN(x*), |CNN(x_t) - CNN(x*)|] beside [CNN(x_t), CNN(x*)]), under Ours-dense on development house 2,
# three run seeds, against the preset's three seeds on the same base (session 26's: h2_dense, h2_dense_s1,
# h2_dense_s2, 10.3 / 15.4 / 13.1 SPL on the same 100 goals). Session 14's diagnostic found that 50 updates learn a
# route through the house but barely the use of the goal; this gives the goal's comparison to the first layer
# instead of leaving it to be learnt. About 12 min a run, alone on the cores. Run from a copy (bash reads a script as
# it goes); session 29 ran it with PYTHONPATH at a frozen worktree of fc6d168, whose code main holds since. The second chain,
# RUNS="u100 u100_s1 u100_s2", twice the navigation updates (about 17 min a run).
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"
base
CMP="--set policy.goal_compare=true"
for item in ${RUNS:-cmp cmp_s1 cmp_s2}; do
  case $item in
    cmp) nav cmp $CMP ;;
    cmp_s1) nav cmp_s1 --seed 1 $CMP ;;
    cmp_s2) nav cmp_s2 --seed 2 $CMP ;;
    # second chain: twice the navigation stage (100 updates); its 50-update snapshot is scored too
    u100|u100_s1|u100_s2) seed=${item#u100}; seed=${seed#_s}
      nav $item --seed ${seed:-0} --set stages.navigate_updates=100
      [ -f runs/h2_$item/eval_curve_00050.json ] || selfnav eval runs/h2_$item --eval-set $ES \
        --checkpoint runs/h2_$item/checkpoints/curve_00050.pt --json > runs/h2_$item.eval50.log 2>&1 ;;
  esac
done
echo "$(date +%T) chain finished"
