#!/bin/bash
# Session 48: a fresh preset base on development house 2 (this checkout had no runs/), its Random evaluation (which
# makes the eval set), and Ours-dense's navigation stage from it with the preset's navigator, three seeds one after
# another (two actors each). The evaluations with and without the search priors run after (search_prior.py). Run
# with PYTHONPATH at a frozen worktree.
source "${CHAIN_LIB:-$(dirname "$0")/../nav_dev_h2/chain_lib.sh}"  # base(), nav(); BASE, ES
base
echo "$(date +%T) base done"
for s in 0 1 2; do nav s48_s$s --seed $s; done
echo "$(date +%T) chain finished"
