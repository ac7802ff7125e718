#!/bin/bash
# Session 47: session 46's loop-erased cloning (gcbcle20, no reward) judged by `selfnav eval`'s own protocol (300
# exploration steps, then each of the 100 goals of the eval set in turn): own goal views and wrong ones, side by
# side. Then Ours' navigation stage (sparse and dense rewards, goals from the SMB, 50 updates) with the feed-forward
# navigator, from the cloning (stages.nav_init=checkpoint) and from the base's CNN (the default nav_init), side by
# side, one actor and one learner thread each, each then evaluated the same way. Run with PYTHONPATH at a frozen
# worktree.
source "${CHAIN_LIB:-$(dirname "$0")/chain_lib.sh}"  # evaluate(), ours_ff()
ES=runs/h2_s44_evalset.npz
D=docs/results/nav_dev_h2/s47
mkdir -p $D
protocol() {  # name: a copy of runs/h2_<name> whose config has the eval protocol (its cloning ran with none)
  [ -d runs/h2_$1_proto ] || { cp -r runs/h2_$1 runs/h2_$1_proto && python - runs/h2_$1_proto/config.json <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["stages"].update(nav_explore_steps=300, nav_respawn=False, nav_goals="memory")
json.dump(c, open(sys.argv[1], "w"), indent=1)
PY
  }
}
protocol gcbcle20
evaluate h2_gcbcle20_proto & evaluate h2_gcbcle20_proto --wrong-goals & wait
echo "$(date +%T) cloning evaluated"
ours_ff s47cl runs/h2_gcbcle20/checkpoints/final.pt --set stages.nav_init=checkpoint & \
  ours_ff s47ff runs/arms_base_h2/checkpoints/final.pt & wait
echo "$(date +%T) chain finished"
