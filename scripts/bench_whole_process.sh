#!/usr/bin/env bash
# Whole-process cost of a run (issue 26, docs/report.md): `cicada run` of
# configs/bench/sphere40_pso_30000.json (30,000 evaluations of a 40-D sphere, --threads 1),
# N times (default 25) per --plots choice, alternating the choices; prints each choice's median
# wall time and µs per evaluation, and the tune loop's own time (metrics.json wall_time_s); then
# where the fixed cost goes: `cicada --version` (process start), `cicada validate` (plus plugin
# loading and config), and a 30-evaluation run of the same config with --plots none (plus the
# staging folder, the best candidate's replay and the files), each the median of N.
#
#   scripts/bench_whole_process.sh [N=25] [choices="html png none"]
#
# Environment: CICADA (the binary, default build/bin/cicada).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-25}
choices=${2:-html png none}
cicada=${CICADA:-build/bin/cicada}
config=configs/bench/sphere40_pso_30000.json
tmp=$(mktemp -d "${TMPDIR:-/tmp}/cicada-whole-process.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
for ((i = 0; i < n; ++i)); do
  for c in $choices; do
    start=$(date +%s.%N)
    "$cicada" run "$config" --threads 1 --quiet --plots "$c" --out "$tmp/out-$c" >/dev/null
    end=$(date +%s.%N)
    echo "$c $(echo "$end - $start" | bc) $(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_time_s'])" "$tmp/out-$c/metrics.json")" >> "$tmp/times"
  done
done
median_of() {  # median wall time of N runs of a command, in seconds
  for ((i = 0; i < n; ++i)); do
    start=$(date +%s.%N); "$@" >/dev/null 2>&1; end=$(date +%s.%N); echo "$end - $start" | bc
  done | sort -g | awk '{a[NR] = $1} END {print (NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2)}'
}
echo "fixed cost: process start $(median_of "$cicada" --version) s;" \
     "validate (plugins, config) $(median_of "$cicada" validate "$config") s;" \
     "30-evaluation run --plots none $(median_of "$cicada" run "$config" --threads 1 --quiet --plots none \
       --set task.optimizer.params.generations=1 --set task.max_evaluations=30 --out "$tmp/small") s"
python3 - "$tmp/times" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
for c in dict.fromkeys(r[0] for r in rows):
    wall = [float(r[1]) for r in rows if r[0] == c]
    loop = [float(r[2]) for r in rows if r[0] == c]
    m = statistics.median(wall)
    print(f"--plots {c:5s} median {m:.3f} s per process ({m / 30000 * 1e6:.2f} us/eval), "
          f"min {min(wall):.3f} max {max(wall):.3f}; tune loop median {statistics.median(loop):.3f} s ({len(wall)} runs)")
PY
