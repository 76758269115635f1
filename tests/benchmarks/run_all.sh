#!/usr/bin/env bash
# Runs every benchmark that was built (bench_pagmo only exists when libpagmo-dev is installed)
# and prints their figures. Not part of CI: benchmarks measure, tests assert.
set -uo pipefail
bin=${1:-build/bin}
status=0
for b in bench_plugin_boundary bench_host_loop bench_tune_threads bench_isolation bench_fuzzy_means bench_nmpc bench_mpc_pid_flight bench_model_service bench_fmu bench_pagmo; do
  if [ -x "$bin/$b" ]; then
    echo "== $b"
    "$bin/$b" || status=1
    echo
  else
    echo "== $b: not built (see docs/performance.md)"
  fi
done
exit $status
