# Sourced by the R chains (rnet_dev_h2/chain_s16.sh, rnet_check_h11/chain_s28.sh): r NAME HOUSE [--set ...] trains
# R alone in runs/NAME (resuming from its last epoch) and evaluates it into runs/NAME/eval.json; a finished run is
# skipped. Every arm starts from the R that session 16's arms ran with, 6 epochs at a constant rate (the cpu preset
# has trained 9 epochs since c7e6c4a, decayed its rate since session 29 and trained 12 since session 30); an arm's own
# --set comes after and wins, and every arm from session 27 on states its epochs.
cd /work/main
source .venv/bin/activate
export OMP_NUM_THREADS=1
r() {  # name, house, overrides...
  name=$1; house=$2; shift 2
  [ -f runs/$name/eval.json ] && return  # finished; otherwise train (resuming from the last epoch) and evaluate
  selfnav rnet train --preset cpu --house $house --out runs/$name --resume --set rnet.epochs=6 --set rnet.lr_schedule=constant "$@" \
      >> runs/$name.log 2>&1 &&
    selfnav rnet eval runs/$name --json > runs/$name/eval.part 2> runs/$name.eval.log &&
    mv runs/$name/eval.part runs/$name/eval.json
  echo "$(date +%T) $name done"
}
