#!/bin/bash
# Prepared in session 16; run in session 17 (h3_e6, h3_w48, then h3_aug and h3_e9, added then; h2_* not run);
# h3_e12 and h3_e9b (its control, today's code) added and run in session 27, after the navigation chain
# (nav_dev_h2/chain_s27.sh).
# On houses 7-8 of the deciding reproduction R reached 0.90 of its label ceiling (issue 12's target: 0.97) while its
# training accuracy was 0.91: a gap of 0.10 between the 24 training walks and fresh walks. Question: at the same
# number of SGD steps, do twice the walks (48 x 5,000 frames, 3 epochs), or augmentation, generalise better than the
# preset's 24 walks for 6 epochs? Does 1.5x the SGD steps (9 epochs)? Development houses 2 and 3 (house 3 was used
# for an earlier reproduction, docs/results/repro_cpu_h34/, not for the deciding one). Alone on the cores: about
# 15 min per R and 1-2 min per evaluation. Results: README.md, last section.
source "$(dirname "$0")/rnet_lib.sh"
for item in ${RUNS:-h3_e6 h3_w48 h2_e6 h2_w48}; do
  case $item in
    h3_e6) r rnet_h3_e6 3 ;;                                          # the preset: 24 walks, 6 epochs
    h3_w48) r rnet_h3_w48 3 --set rnet.n_walks=48 --set rnet.epochs=3 ;;
    h2_e6) r rnet_h2_e6b 2 ;;                                         # session 10's rnet_h2_e6 gave 0.863
    h2_w48) r rnet_h2_w48 2 --set rnet.n_walks=48 --set rnet.epochs=3 ;;
    h3_aug) r rnet_h3_aug 3 --set rnet.augment_shift=4 ;;               # the preset's walks and epochs, augmented
    h3_e9) r rnet_h3_e9 3 --set rnet.epochs=9 ;;                         # the preset's walks, 1.5x the SGD steps
    h3_e12) r rnet_h3_e12 3 --set rnet.epochs=12 ;;                      # session 27: 2x the SGD steps of 6 epochs
    h3_e9b) r rnet_h3_e9b 3 --set rnet.epochs=9 ;;                       # session 27: the preset, h3_e12's control
  esac
done
echo "$(date +%T) chain finished"
