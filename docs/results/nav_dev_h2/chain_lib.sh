# Shared by the chain scripts from session 13 on: session 12's base and eval set on development house 2; nav trains a
# navigation stage from that base under the paper's protocol and evaluates it; one trains session 14's diagnostic
# setting (the supervised baseline, no exploration phase, respawn, one actor and one learner thread), with SUP;
# entrance and judge run entrance_trials.py (from session 45 on); clone trains gcbc.py on session 46's walks;
# evaluate and ours_ff (session 47) run `selfnav eval`'s protocol and Ours' navigation stage with the ff navigator.
cd /work/main
mkdir -p runs  # a fresh checkout has none
source .venv/bin/activate
export OMP_NUM_THREADS=1
BASE=runs/dev_h2_base/checkpoints/final.pt
ES=runs/dev_h2_base/evalset.npz
base() {  # the base (R and exploration, about 35 minutes) and its eval set, made when runs/ lost them
  [ -f $BASE ] || selfnav train --preset cpu --house 2 --out runs/dev_h2_base --set stages.navigate_updates=0 \
    --no-progress > runs/dev_h2_base.log 2>&1
  [ -f runs/dev_h2_base/eval_random.json ] || selfnav eval runs/dev_h2_base --random --json \
    > runs/dev_h2_base.random.log 2>&1   # makes $ES (the run's default eval set) when absent
}
nav() {  # name, overrides...: trains runs/h2_<name> (two actors) and evaluates it, unless done
  name=$1; shift
  [ -f runs/h2_$name/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out runs/h2_$name --init-from $BASE --init-stage navigate --no-progress "$@" > runs/h2_$name.log 2>&1
  [ -f runs/h2_$name/eval.json ] || selfnav eval runs/h2_$name --eval-set $ES --json > runs/h2_$name.eval.log 2>&1
  if [ -f runs/h2_$name/eval.json ]; then echo "$(date +%T) $name done"; else echo "$(date +%T) $name FAILED"; fi
}
SUP="--set stages.navigate_policy=ff --set stages.nav_goals=evalset --set stages.nav_respawn=true --set stages.nav_explore_steps=0"
one() {  # name, overrides...: trains runs/h2_<name> unless it is finished
  name=$1; shift
  [ -f runs/h2_$name/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out runs/h2_$name --init-from $BASE --init-stage navigate --actors 1 --threads 1 --no-progress $SUP "$@" > runs/h2_$name.log 2>&1
  echo "$(date +%T) $name done"
}
entrance() {  # name, entrance_trials.py flags...: judges runs/h2_<name> from the entrance on $ES's goals, quietly
  python docs/results/nav_dev_h2/entrance_trials.py runs/h2_$1 --eval-set $ES "${@:2}" > /dev/null 2>&1
}
judge() {  # name, goal range, trials per goal: its own goal views and wrong ones side by side, into $D/<name>_<range>{,_wrong}.json
  entrance $1 --goals $2 --trials $3 --json $D/$1_$2.json & entrance $1 --goals $2 --trials $3 --wrong-goals --json $D/$1_$2_wrong.json & wait
}
clone() {  # name, gcbc.py train flags...: clones session 46's walks into runs/h2_<name>, its gcbc.json into $D
  [ -f runs/h2_$1/checkpoints/final.pt ] || python docs/results/nav_dev_h2/gcbc.py train runs/arms_base_h2 --walks runs/gcbc_walks_h2_s0.npz --walks runs/gcbc_walks_h2_s1.npz --out runs/h2_$1 --steps 3000 "${@:2}" $SUP > runs/h2_$1.log 2>&1
  cp runs/h2_$1/gcbc.json $D/$1.json || { echo "$(date +%T) $1 FAILED"; return 1; }; echo "$(date +%T) $1 done"
}
evaluate() {  # run folder, eval flags...: `selfnav eval` on $ES (its protocol), its JSON into $D/<run>[_wrong].json
  selfnav eval runs/$1 --eval-set $ES --threads 1 --json "${@:2}" > $D/$1$([ -n "$2" ] && echo _wrong).json 2> runs/$1.eval$2.log
}
ours_ff() {  # name, init checkpoint, overrides...: Ours' navigation stage with the ff navigator, one actor and one
  # learner thread, into runs/h2_<name> unless it is finished; then evaluate (session 47)
  [ -f runs/h2_$1/checkpoints/final.pt ] || selfnav train --preset cpu --house 2 --out runs/h2_$1 --init-from $2 \
    --init-stage navigate --actors 1 --threads 1 --no-progress --set stages.navigate_policy=ff "${@:3}" \
    > runs/h2_$1.log 2>&1
  evaluate h2_$1
  echo "$(date +%T) $1 done"
}
