# Shared by chain_s14.sh and chain_s15.sh: session 14's diagnostic setting (the supervised baseline, no exploration
# phase, respawn, 50 updates from session 12's base on development house 2, one actor and one learner thread).
cd /work/main
source .venv/bin/activate
export OMP_NUM_THREADS=1
BASE=runs/dev_h2_base/checkpoints/final.pt
SUP="--set stages.navigate_policy=ff --set stages.nav_goals=evalset --set stages.nav_respawn=true --set stages.nav_explore_steps=0"
one() {  # name, overrides...: trains runs/h2_<name> unless it is finished
  name=$1; shift
  [ -f runs/h2_$name/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out runs/h2_$name --init-from $BASE --init-stage navigate --actors 1 --threads 1 --no-progress $SUP "$@" > runs/h2_$name.log 2>&1
  echo "$(date +%T) $name done"
}
