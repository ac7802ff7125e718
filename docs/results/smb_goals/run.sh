#!/bin/bash
# The measurement of README.md: the trained runs of the houses 9-10 check that survived in runs/ (house 9 seeds 1-2,
# house 10 seeds 0-1), 40 goals per arm and run, two processes on the two cores. Ours-dense with two samples of
# episodes (seeds 0 and 1000), Ours-sparse with one (seed 0).
cd "$(dirname "$0")/../../.." || exit 1
R=runs/repro_cpu3_h910
export OMP_NUM_THREADS=1
for item in ${ITEMS:-ours_dense:0 ours_sparse:0 ours_dense:1000}; do
  m=${item%:*}; seed=${item#*:}
  tag=${m}$([ "$seed" = 0 ] || echo "_s$seed")
  PY=".venv/bin/python docs/results/smb_goals/smb_goals.py --goals ${GOALS:-40} --seed $seed"
  $PY $R/house_9/seed_1/$m $R/house_10/$m --out runs/smb_goals_${tag}_a.json &
  $PY $R/house_9/seed_2/$m $R/house_10/seed_1/$m --out runs/smb_goals_${tag}_b.json
  wait
  cp runs/smb_goals_${tag}_a.json runs/smb_goals_${tag}_b.json docs/results/smb_goals/
done
