#!/bin/bash
# Session 30: two more levers for R under the cpu preset's cosine rate (9 epochs from 0.05, runs/rnet_h3_e9cos 0.890
# and runs/rnet_h11_e9cos 0.870 on fresh walks), same walks (seed 0), houses 11 then 3: (a) 12 epochs with the
# cosine rate (12 epochs at a constant rate and the cosine rate at 9 each gained +0.5 points: do they add up?);
# (b) weight decay 5e-4 (the usual value for ResNets under SGD, against the paper's 1e-7; R's final training accuracy,
# 0.92, is above its fresh-walk label ceiling, 0.91). Alone on the cores: about 15-25 min per R. Run from a copy.
source /work/main/docs/results/rnet_dev_h2/rnet_lib.sh
COS="--set rnet.epochs=9 --set rnet.lr_schedule=cosine"
for item in ${RUNS:-h11_e12cos h11_wd h3_e12cos h3_wd}; do
  case $item in
    h11_e12cos) r rnet_h11_e12cos 11 $COS --set rnet.epochs=12 ;;
    h3_e12cos) r rnet_h3_e12cos 3 $COS --set rnet.epochs=12 ;;
    h11_wd) r rnet_h11_wd 11 $COS --set rnet.weight_decay=0.0005 ;;
    h3_wd) r rnet_h3_wd 3 $COS --set rnet.weight_decay=0.0005 ;;
  esac
done
echo "$(date +%T) chain finished"
