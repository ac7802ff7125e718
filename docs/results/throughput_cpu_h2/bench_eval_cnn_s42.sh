# Session 42: `selfnav eval` with the policy CNN frozen (runtime.inference_cnn=true) and eager, alternating, on one
# thread, nothing else running. Prints one JSON line per evaluation (bench_eval_cnn_s42.jsonl).
# Prepared from the navigation arm of bench_stage_arms.py (ARMS_STAGE=navigate, arm 2x2_t1):
#   cp -r runs/arms_2x2_t1 runs/evalab_frozen; cp -r runs/arms_2x2_t1 runs/evalab_eager
#   and "inference_cnn": false in runs/evalab_eager/config.json's runtime section.
cd "$(dirname "$0")/../../.." || exit 1
for arm in frozen eager eager frozen; do
  t0=$(date +%s.%N)
  OMP_NUM_THREADS=1 .venv/bin/python -m selfnav eval runs/evalab_$arm --eval-set runs/evalab_set.npz --goals 20 \
    --threads 1 --json > runs/evalab_$arm.out 2>&1
  t1=$(date +%s.%N)
  spl=$(python3 -c "import json; print(json.load(open('runs/evalab_$arm/eval.json'))['spl'])")
  echo "{\"arm\": \"$arm\", \"wall_s\": $(echo "$t1 - $t0" | bc), \"spl\": $spl}"
done
