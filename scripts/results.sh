#!/usr/bin/env bash
# Regenerate every folder of docs/results/ (the commands of their README.md files), trainings first. Hours on
# 2 cores; not part of CI. Runs land in runs/ (git-ignored); rerunning resumes finished and half-finished work
# (sweep, campaign, tune and the fleet scripts skip what is done).
#     make results                 # or: bash scripts/results.sh
set -euo pipefail
cd "$(dirname "$0")/.."
A=.venv/bin/attitude-rl
P=.venv/bin/python
MTB=scenarios/mtb/fault-mid-slew-30.yaml,scenarios/mtb/fault-mid-slew-90.yaml,scenarios/mtb/rw1-fault.yaml,scenarios/mtb/rw2-fault.yaml,scenarios/mtb/rw3-fault.yaml,scenarios/mtb/rw0-degraded-50.yaml,scenarios/mtb/rw0-stuck-torque.yaml,scenarios/mtb/disturbances-x3.yaml,scenarios/mtb/sensor-noise.yaml
WO=${MTB//scenarios\/mtb\//scenarios\/}

# trainings (each sweep ships nothing: `ship` below writes policies/ explicitly)
$A sweep --algos td3hd,td3,ppo,a2c --seeds 0,1,2 --out runs/residual --no-ship
$A sweep --algos td3hd,td3,ppo,a2c --seeds 0,1,2 --config configs/direct --out runs/direct --no-ship
$A sweep --algos td3hd,td3,ppo,a2c --seeds 0,1,2 --config configs/direct-paper --out runs/direct-paper --no-ship
$A sweep --algos td3hd --seeds 0,1,2 --config configs/direct-guided --out runs/direct-guided --no-ship
$A sweep --algos td3hd --seeds 0,1,2 --config configs/direct-anchored --out runs/direct-anchored --no-ship
$A sweep --algos td3 --seeds 0,1,2 --config configs/direct-guided --out runs/direct-guided-td3 --no-ship
$A sweep --algos td3hd --seeds 0,1,2 --config configs/flight/td3hd.yaml --out runs/flight3 --no-ship
$A sweep --algos td3hd --seeds 0,1,2 --config configs/flight-mtb/td3hd.yaml --out runs/flight-mtb --no-ship
$P scripts/fleet_train.py --algos td3hd --seeds 0,1,2 --out runs/fleet
for s in 0 1 2; do  # the fleet-wide policy: a finished run is skipped, one with checkpoints resumed
  r=runs/fleet-wide/td3hd-s$s
  [ -f $r/manifest.json ] || $A train --algo td3hd --config configs/fleet-wide/td3hd.yaml --seed $s --out $r \
      $( [ -d $r/checkpoints ] && echo --resume )
done

# studies of the runs
$P scripts/direct_study.py runs/residual --out docs/results/retrain --label residual
for c in direct direct-paper direct-guided direct-anchored; do
  $P scripts/direct_study.py runs/$c --out docs/results/$c --label $c
done
$P scripts/direct_study.py runs/direct-guided-td3 --out docs/results/direct-guided-td3 --label direct-guided
$P scripts/post_fault_by_seed.py runs/flight3/td3hd-s0 runs/flight3/td3hd-s1 runs/flight3/td3hd-s2 --null-space-gain 0 \
    --out docs/results/flight/post_fault_by_seed.json
$P benchmarks/bench_learn.py --configs configs/td3hd-paper.yaml,configs/td3hd.yaml --seeds 0,1,2 --max-minutes 12 \
    --validate-every-s 15 --workers 2 --steps 1500000 --out docs/results/learn
$P benchmarks/bench_learn.py --configs configs/direct/td3hd.yaml --seeds 0,1,2 --validate-every-steps 50000 --bar pd \
    --workers 2 --max-minutes 12 --steps 800000 --out docs/results/learn-direct-plain
$P benchmarks/bench_learn.py --configs configs/direct-anchored/td3hd.yaml --seeds 0,1,2 --validate-every-steps 20000 \
    --bar pd --workers 1 --out docs/results/learn-direct

# the classical side and the comparisons of the shipped controllers
$P scripts/tune_pid.py --runs 54 --out docs/results/tuning
$P scripts/tune_pid.py --runs 54 --null-space-gains 0,5e-6,1e-5,2e-5,4e-5,8e-5 --out docs/results/tuning
$P scripts/tune_monitor.py --policies runs/flight3/td3hd-s0,runs/flight3/td3hd-s1,runs/flight3/td3hd-s2 \
    --limits off,0.4,0.3,0.2,0.15,0.1,0.05 --out docs/results/tuning
# the flight-mode policies, chosen on the tuning cases with the tuned monitor (policies/flight/ holds no seeds/)
$A ship --algo td3hd runs/flight3/td3hd-s0 runs/flight3/td3hd-s1 runs/flight3/td3hd-s2 --policies policies/flight \
    --select validation
$A ship --algo td3hd runs/flight-mtb/td3hd-s0 runs/flight-mtb/td3hd-s1 runs/flight-mtb/td3hd-s2 \
    --policies policies/flight-mtb --select validation --with-seeds
$P scripts/tune_mtb.py --out docs/results/tuning
$P scripts/fleet_study.py
$A ship --algo td3hd runs/fleet-wide/td3hd-s0 runs/fleet-wide/td3hd-s1 runs/fleet-wide/td3hd-s2 \
    --policies policies/fleet-wide --select validation --with-seeds --checkpoint validation
$P scripts/fleet_policy.py
$A campaign --controllers pd,pd-fdir,pid-fdir,pid-oracle,td3hd,td3hd-flight --seeds 300,301 --runs 100 \
    --duration-s 1500 --requirement-deg 0.25 --scenarios "$MTB" --out docs/results/campaign
$A campaign --controllers pd,pd-fdir,pid-fdir,pid-oracle,td3hd,td3hd-flight --seeds 0,1 --runs 100 \
    --duration-s 1500 --scenarios "$WO" --out docs/results/campaign-wheels-only
$A campaign --controllers pid-fdir,pid-oracle,td3hd-flight,td3hd-flight-mtb --seeds 300,301 --runs 100 \
    --duration-s 1500 --requirement-deg 0.25 --scenarios "$MTB" --out docs/results/campaign-flight-mtb
$P scripts/mission_day.py --controllers pid-fdir,td3hd-flight,pd-fdir --out docs/results/mtb
$P scripts/mission_day.py --controllers td3hd-flight-mtb --out docs/results/mtb --name day-flight-mtb.csv
$A paper --out docs/results/paper
