# Shared by session 49's chains (sourced after nav_dev_h2/chain_lib.sh, which sets BASE and ES): arm trains Ours'
# navigation stage from the base (two actors) and evaluates it by `selfnav eval`'s protocol with its own and with
# wrong goal views, the two evaluations side by side on one thread each, their JSON into $D (s49/ unless set); from
# session 51 on it also keeps the run's navigation training rows there (train_rows.py); from session 52 on the house
# is HOUSE's (2 unless set), the run folders runs/h<HOUSE>_<name>.
D=${D:-docs/results/goal_reach_full/s49}
HOUSE=${HOUSE:-2}
mkdir -p $D
ev() {  # run name, output name, eval flags...
  selfnav eval runs/h${HOUSE}_$1 --eval-set $ES --threads 1 --json "${@:3}" > $D/$2.json 2>> runs/s49.eval.log
}
arm() {  # name, overrides...: train runs/h<HOUSE>_<name> unless finished, then its own and wrong-goal evaluations
  name=$1; shift
  [ -f runs/h${HOUSE}_$name/checkpoints/final.pt ] || selfnav train --preset cpu --house $HOUSE \
    --out runs/h${HOUSE}_$name --init-from $BASE --init-stage navigate --no-progress "$@" > runs/h${HOUSE}_$name.log 2>&1
  [ -s $D/${name}_train.json ] || python docs/results/goal_reach_full/train_rows.py runs/h${HOUSE}_$name --out $D
  [ -s $D/$name.json ] || ev $name $name & [ -s $D/${name}_wrong.json ] || ev $name ${name}_wrong --wrong-goals & wait
  echo "$(date +%T) $name done"
}
