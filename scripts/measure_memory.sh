#!/usr/bin/env bash
# Peak memory of a PSO sphere tune (configs/memory_sphere_10000_pso.json) against the size of the
# candidates themselves (issue 11, docs/performance.md "Memory").
#
#   scripts/measure_memory.sh [dim=10000] [swarm=40]
#
# Runs the tune at `dim` and at dim 10 (the process's baseline: libraries, plugins, the graph),
# each with peak RSS from GNU time (Debian package `time`), and prints the growth above the
# baseline against the candidates' own size: the batch (swarm x dim x 8 bytes), held once by the
# host (ask/tell passes candidates in host-owned buffers) and three times by PSO (positions,
# velocities, personal bests), 4 copies in all. Exits 1 when the growth is above 2x those 4 copies.
# It also prints the ratio to PSO's 3 arrays alone. CICADA_CLI overrides build/bin/cicada.
set -euo pipefail
cd "$(dirname "$0")/.."
dim=${1:-10000}
swarm=${2:-40}
cli=${CICADA_CLI:-build/bin/cicada}
config=configs/memory_sphere_10000_pso.json
[ -x /usr/bin/time ] || { echo "measure_memory: needs GNU time (apt-get install time)" >&2; exit 2; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# gnuplot draws the plots in a child process of about 21 MB, and a child's peak counts in the
# parent's: a stand-in that draws nothing keeps the figure cicada's own.
mkdir "$work/bin"
printf '#!/bin/sh\nexit 0\n' >"$work/bin/gnuplot"
chmod +x "$work/bin/gnuplot"

peak_kib() {  # peak RSS in KiB of one run at dimension $1
  PATH="$work/bin:$PATH" /usr/bin/time -f %M -o "$work/rss_$1" "$cli" run "$config" --out "$work/run_$1" \
    --quiet --set "components.f.params.dim=$1" --set "task.optimizer.params.swarm_size=$swarm" >/dev/null
  tail -n 1 "$work/rss_$1"
}

base=$(peak_kib 10)
peak=$(peak_kib "$dim")
batch=$((swarm * dim * 8))
awk -v d="$dim" -v s="$swarm" -v b="$base" -v p="$peak" -v batch="$batch" 'BEGIN {
  grow = (p - b) * 1024; own = 4 * batch
  printf "dim %d, swarm %d: peak RSS %.1f MiB, baseline (dim 10) %.1f MiB, growth %.1f MiB\n", d, s, p / 1024, b / 1024, grow / 1048576
  printf "candidates: batch %.1f MiB, x 4 copies (host batch + positions, velocities, personal bests) %.1f MiB\n", batch / 1048576, own / 1048576
  printf "growth / 4 copies = %.2f (limit 2); growth / PSO'"'"'s 3 arrays alone = %.2f\n", grow / own, grow / (3 * batch)
  exit grow / own > 2 ? 1 : 0
}'
