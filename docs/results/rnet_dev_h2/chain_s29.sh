#!/bin/bash
# Session 29: R's learning rate decayed along half a cosine to 0 over its 9 epochs (rnet.lr_schedule=cosine), against
# the preset's constant rate, same walks (seed 0): on development house 3 (the constant rate's 9 epochs:
# runs/rnet_h3_e9b, 0.885 on fresh walks), then on house 11, which nobody tuned R on (runs/rnet_h11_e9, 0.865,
# 95.1% of its ceiling). A rate that falls at the end is the usual last step of SGD on ResNets; 12 epochs at a
# constant rate gained +0.5 points on both houses. Alone on the cores: about 15-20 min per R and 1-2 min per
# evaluation. Run from a copy (bash reads a script as it goes); the second chain:
#   RUNS="h3_e9cos_lr10 h11_e9cos_lr10" bash chain_s29.sh
source /work/main/docs/results/rnet_dev_h2/rnet_lib.sh
for item in ${RUNS:-h3_e9cos h11_e9cos}; do
  case $item in
    h3_e9cos) r rnet_h3_e9cos 3 --set rnet.epochs=9 --set rnet.lr_schedule=cosine ;;
    h11_e9cos) r rnet_h11_e9cos 11 --set rnet.epochs=9 --set rnet.lr_schedule=cosine ;;
    # second chain, after the first's +0.5 points on both houses: twice the peak rate (the paper's 0.1), still
    # decayed to 0; an under-trained R may take the larger steps now that the last ones are small
    h3_e9cos_lr10) r rnet_h3_e9cos_lr10 3 --set rnet.epochs=9 --set rnet.lr_schedule=cosine --set rnet.lr=0.1 ;;
    h11_e9cos_lr10) r rnet_h11_e9cos_lr10 11 --set rnet.epochs=9 --set rnet.lr_schedule=cosine --set rnet.lr=0.1 ;;
  esac
done
echo "$(date +%T) chain finished"
