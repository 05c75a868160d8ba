#!/bin/bash
# Retrain every shipped policy: 3 seeds x {td3hd, td3, ppo, a2c} with the committed configs, as two queues
# (one per core of the 2-core machine they were trained on), then ship the best seed of each to policies/.
# Run from the repository root after `make test` (or any command that creates .venv). The same with Ray (resumable,
# a live table, shipping at the end; runs/ALGO-sSEED as here):
#   .venv/bin/attitude-rl sweep --algos td3hd,td3,ppo,a2c --seeds 0,1,2 --out runs --policies policies
set -e
export OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1
train() { .venv/bin/attitude-rl train --algo "$1" --seed "$2" --out "runs/$1-s$2" > "runs/$1-s$2.log" 2>&1; }
mkdir -p runs
( train td3hd 0; train td3hd 1; for s in 0 1 2; do train ppo $s; done ) &
( train td3hd 2; for s in 0 1 2; do train td3 $s; done; for s in 0 1 2; do train a2c $s; done ) &
wait
for a in td3hd td3 ppo a2c; do .venv/bin/attitude-rl ship --algo $a runs/$a-s0 runs/$a-s1 runs/$a-s2; done
