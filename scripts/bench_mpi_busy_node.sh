#!/bin/bash
# cicada-mpi on a busy node (docs/mpi.md, "Efficiency"): a CPU-bound process shares core 1 with
# rank 1 (mpirun binds each of 2 ranks to one core), and the MPC-PID tune runs with the batches
# handed out evenly (static), in chunks (dynamic) and as cicada-mpi chooses (auto), alternately,
# three times each. Prints the tune's wall time (metrics.json wall_time_s) per run.
#   scripts/bench_mpi_busy_node.sh [BUILD]   (N=evaluations, default 1000)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
N=${N:-1000}
cfg=$ROOT/configs/quadrotor_mpc_pid_spiral_tune_cpso.json
M="mpirun --allow-run-as-root --oversubscribe --mca btl self,vader --mca btl_vader_single_copy_mechanism none"
w() { python3 -c "import json,sys;print(round(json.load(open(sys.argv[1] + '/metrics.json'))['wall_time_s'],3))" "$1"; }
tmp=$(mktemp -d)
taskset -c 1 sh -c 'while :; do :; done' & hog=$!
trap 'kill $hog; rm -rf "$tmp"' EXIT
for rep in 1 2 3; do
  line=""
  for mode in static dynamic auto; do
    CICADA_MPI_HAND_OUT=$mode $M -n 2 $BUILD/bin/cicada-mpi run $cfg --out $tmp/$mode$rep --quiet --threads 1 --set task.max_evaluations=$N
    line="$line $mode=$(w $tmp/$mode$rep)"
  done
  echo $line
done
