#!/usr/bin/env bash
# Speed of the working tree against a revision: builds REV's benchmarks in a temporary folder
# (git worktree + ccache), then runs each benchmark alternately from REV's build and from this
# tree's (old, new, new, old, ...), `repeats` times, and prints every figure's ratio new/old as
# the median and the min-max over the repeats (< 1: the working tree is faster, for times).
# Run it before any change to the runtime's loop, the SDK's call path or a plugin on the hot path
# (docs/performance.md), and quote its output.
#
#   scripts/bench_against.sh REV [repeats=3]
#
# Environment: BUILD_DIR (this tree's build, default build/), JOBS (default 2),
# BENCH_ONLY (space-separated benchmark names to run, default all that REV has),
# BENCH_CONFIGS (committed configs run whole by `cicada run`, timed alternately as the benchmarks
# are and their CSV outputs compared old against new; default below; "none" to skip),
# OLD_BUILD (an existing build folder of REV to use instead of building one), SKIP_NEW_BUILD=1
# (this tree's build is up to date: do not build it), KEEP_OUTPUT=1 (keep every raw output, to
# quote figures the summary does not show).
# The build uses ccache when it is installed (CCACHE_DIR, CCACHE_BASEDIR as set by the caller).
# REV's build folder sits inside its worktree (src/build), as build/ sits in this tree, so that
# with a CCACHE_BASEDIR above both (and TMPDIR below it) the compiler's relative paths are the
# same and unchanged files come from the cache.
set -euo pipefail

rev=${1:?usage: scripts/bench_against.sh REV [repeats=3]}
repeats=${2:-3}
root=$(git rev-parse --show-toplevel)
new_build=${BUILD_DIR:-$root/build}
jobs=${JOBS:-2}
old_hash=$(git -C "$root" rev-parse --short "$rev^{commit}")

# name|arguments: the figures come from the lines parsed in the Python part below.
benches=(
  "bench_plugin_boundary|9"
  "bench_host_loop|7"
  "bench_tune_threads|@OUT@ 5"
  "bench_mpc_pid_flight|21 20 @OUT@"
  "bench_nmpc|3"
  "bench_bsm1|5"
  "bench_ieee123|15"
)

tmp=$(mktemp -d "${TMPDIR:-/tmp}/cicada-bench-against-$old_hash.XXXXXX")
cleanup() {
  git -C "$root" worktree remove --force "$tmp/src" >/dev/null 2>&1 || true
  if [ -n "${KEEP_OUTPUT:-}" ]; then echo "== raw outputs kept in $tmp/out" >&2; else rm -rf "$tmp"; fi
}
trap cleanup EXIT

launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi

old_build=${OLD_BUILD:-$tmp/src/build}
if [ -z "${OLD_BUILD:-}" ]; then
  echo "== building $rev ($old_hash) in $tmp" >&2
  git -C "$root" worktree add --detach "$tmp/src" "$old_hash" >/dev/null 2>&1
  cmake -S "$tmp/src" -B "$old_build" -DCMAKE_BUILD_TYPE=Release -DCICADA_BUILD_TESTS=OFF "${launcher[@]}" >/dev/null
  # Everything but the tests: the benchmarks load plugins from their own build's folder.
  nice cmake --build "$old_build" -j"$jobs" >"$tmp/build-old.log" 2>&1 || { tail -30 "$tmp/build-old.log" >&2; exit 1; }
fi
if [ -z "${SKIP_NEW_BUILD:-}" ]; then
  echo "== building the working tree in $new_build" >&2
  nice cmake --build "$new_build" -j"$jobs" >"$tmp/build-new.log" 2>&1 || { tail -30 "$tmp/build-new.log" >&2; exit 1; }
fi

mkdir -p "$tmp/out"
run() {  # which name args repeat
  local which=$1 name=$2 args=$3 r=$4 dir
  if [ "$which" = old ]; then dir=$old_build/bin; else dir=$new_build/bin; fi
  args=${args//@OUT@/$tmp/run-$which}
  # shellcheck disable=SC2086
  "$dir/$name" $args >"$tmp/out/$name.$which.$r" 2>&1 || echo "($name exited $?)" >>"$tmp/out/$name.$which.$r"
}

echo "== load before: $(uptime)" >&2
for entry in "${benches[@]}"; do
  name=${entry%%|*}
  args=${entry#*|}
  if [ -n "${BENCH_ONLY:-}" ] && [[ " $BENCH_ONLY " != *" $name "* ]]; then continue; fi
  if [ ! -x "$old_build/bin/$name" ] || [ ! -x "$new_build/bin/$name" ]; then
    echo "$name: not built at $old_hash or here, skipped" >&2
    continue
  fi
  echo "== $name $args ($repeats alternating pairs)" >&2
  for ((r = 1; r <= repeats; r++)); do
    if ((r % 2)); then run old "$name" "$args" "$r"; run new "$name" "$args" "$r"
    else run new "$name" "$args" "$r"; run old "$name" "$args" "$r"; fi
  done
done

# Whole runs: the user's view (process start, plugin loading, files) and the check that outputs
# stay bit-identical. A config that REV does not have is skipped with a note.
configs=(${BENCH_CONFIGS:-quickstart_narx_pid_pso compare_grouped_cpso_pso_ga bsm1_open_loop_dry nmpc_cstr_true nmpc_narx_asfm ieee123_vdm_unity_pf})
[ "${configs[*]}" = none ] && configs=()
old_src=$(cd "$old_build/.." && pwd)
run_config() {  # which config repeat: appends "seconds" to $tmp/out/run.<config>.<which>
  local which=$1 config=$2 r=$3 dir src start end
  if [ "$which" = old ]; then dir=$old_build/bin; src=$old_src; else dir=$new_build/bin; src=$root; fi
  rm -rf "$tmp/runs/$config.$which"
  start=$(date +%s.%N)
  (cd "$src" && "$dir/cicada" run "configs/$config.json" --out "$tmp/runs/$config.$which" --threads 1 --quiet \
     >"$tmp/runs/$config.$which.log" 2>&1) || echo "($config exited $? with $which)" >>"$tmp/out/run-failures"
  end=$(date +%s.%N)
  awk "BEGIN { print $end - $start }" >>"$tmp/out/run.$config.$which"
  if [ "$r" = 1 ]; then rm -rf "$tmp/runs/$config.$which.first"; cp -r "$tmp/runs/$config.$which" "$tmp/runs/$config.$which.first"; fi
}
mkdir -p "$tmp/runs"
for config in "${configs[@]}"; do
  if [ ! -f "$old_src/configs/$config.json" ] || [ ! -f "$root/configs/$config.json" ]; then
    echo "$config: not a committed config at $old_hash or here, skipped" >&2
    continue
  fi
  echo "== cicada run configs/$config.json ($repeats alternating pairs)" >&2
  for ((r = 1; r <= repeats; r++)); do
    if ((r % 2)); then run_config old "$config" "$r"; run_config new "$config" "$r"
    else run_config new "$config" "$r"; run_config old "$config" "$r"; fi
  done
done
echo "== load after: $(uptime)" >&2

python3 - "$tmp/out" "$repeats" "$old_hash" <<'PY'
import os, re, statistics, sys
out, repeats, rev = sys.argv[1], int(sys.argv[2]), sys.argv[3]
num = r"([0-9]+(?:\.[0-9]+)?(?:e[-+]?[0-9]+)?)"
# Per benchmark: (figure name, regex; several matches in one output give their median).
rules = {
    "bench_plugin_boundary": [
        ("generic loop ms", r"through plugins :\s+" + num + r" ms"),
        ("loop kernel ms", r"loop kernel     :\s+" + num + r" ms"),
        ("inline C++ ms", r"inline C\+\+      :\s+" + num + r" ms"),
        ("ratio generic/inline", r"generic loop: " + num),
        ("ratio kernel/inline", r"loop kernel : " + num),
    ],
    "bench_host_loop": [(None, r"^  (\S.*?\S)\s+" + num + r" ms\s+[0-9.]+ ns/step\s+ratio")],
    "bench_tune_threads": [
        ("1 thread evaluations/s", r"threads 1: \d+ evaluations in [0-9.]+ s \(" + num + r" evaluations/s\)"),
        ("2 threads evaluations/s", r"threads 2: \d+ evaluations in [0-9.]+ s \(" + num + r" evaluations/s\)"),
        ("speed-up 2/1 threads (median per repeat)", r"speed-up 2 threads / 1 thread: [0-9.]+ of the medians, " + num),
    ],
    "bench_mpc_pid_flight": [
        ("MPC-PID flight ms", r"MPC-PID     :\s+" + num + r" ms"),
        ("PID cascade flight ms", r"PID cascade :\s+" + num + r" ms"),
        ("CPSO tuning s", r"flights in " + num + r" s"),
    ],
    "bench_nmpc": [(None, r"^(\S.*)\n\s+step mean CPU " + num + r" us")],
    "bench_bsm1": [("CPU ms (median)", r"CPU  median of \d+:\s+" + num + r" ms")],
    "bench_ieee123": [(None, r"^  (\S.*?\S)\s+median\s+" + num + r" us/eval")],
}

def figures(text, rule):
    got = {}
    for label, rx in rule:
        for m in re.finditer(rx, text, re.M):
            key = label if label else m.group(1).strip()
            got.setdefault(key, []).append(float(m.group(m.lastindex)))
    return {k: statistics.median(v) for k, v in got.items()}

print(f"new (working tree) / old ({rev}), {repeats} alternating pairs: median (min-max) of the per-pair ratios")
for name, rule in rules.items():
    pairs = []
    for r in range(1, repeats + 1):
        paths = [os.path.join(out, f"{name}.{w}.{r}") for w in ("old", "new")]
        if not all(os.path.exists(p) for p in paths):
            break
        old, new = (figures(open(p).read(), rule) for p in paths)
        pairs.append((old, new))
    if not pairs:
        continue
    print(name)
    for key in sorted(set(pairs[0][1]) - set(pairs[0][0])):
        news = [n[key] for o, n in pairs if key in n]
        print(f"  {key:45s} new only: median {statistics.median(news):.6g} ({min(news):.6g}-{max(news):.6g})")
    for key in pairs[0][0]:
        ratios = [n[key] / o[key] for o, n in pairs if key in n and key in o and o[key] > 0]
        olds = [o[key] for o, n in pairs if key in o]
        news = [n[key] for o, n in pairs if key in n]
        if not ratios:
            print(f"  {key:45s} (not in both outputs)")
            continue
        print(f"  {key:45s} {statistics.median(ratios):6.3f} ({min(ratios):.3f}-{max(ratios):.3f})"
              f"   old median {statistics.median(olds):.6g}, new median {statistics.median(news):.6g}")
PY
python3 - "$tmp" "$old_hash" "${configs[@]}" <<'PY'
import filecmp, os, statistics, sys
tmp, rev, configs = sys.argv[1], sys.argv[2], sys.argv[3:]
shown = False
for config in configs:
    times = {}
    for which in ("old", "new"):
        path = os.path.join(tmp, "out", f"run.{config}.{which}")
        if os.path.exists(path):
            times[which] = [float(x) for x in open(path).read().split()]
    if len(times) < 2:
        continue
    if not shown:
        print(f"whole runs, `cicada run CONFIG --threads 1`, new / old ({rev}): median (min-max) of the per-pair ratios")
        shown = True
    ratios = [n / o for o, n in zip(times["old"], times["new"]) if o > 0]
    # The CSV files both runs wrote, compared byte for byte, then without their header line
    # (headers may change by design, the numbers may not).
    old_dir, new_dir = (os.path.join(tmp, "runs", f"{config}.{w}.first") for w in ("old", "new"))
    csvs = sorted(set(f for f in os.listdir(old_dir) if f.endswith(".csv")) &
                  set(f for f in os.listdir(new_dir) if f.endswith(".csv")))
    same, body_only, differ = [], [], []
    for f in csvs:
        a, b = os.path.join(old_dir, f), os.path.join(new_dir, f)
        if filecmp.cmp(a, b, shallow=False):
            same.append(f)
        elif open(a).read().split("\n", 1)[1:] == open(b).read().split("\n", 1)[1:]:
            body_only.append(f)
        else:
            differ.append(f)
    verdict = "bit-identical" if not differ and not body_only else (
        "numbers bit-identical, header differs: " + " ".join(body_only) if not differ else
        "OUTPUTS DIFFER: " + " ".join(differ))
    print(f"  {config:45s} {statistics.median(ratios):6.3f} ({min(ratios):.3f}-{max(ratios):.3f})"
          f"   old median {statistics.median(times['old']):.3f} s, new median {statistics.median(times['new']):.3f} s;"
          f" {len(csvs)} CSV files {verdict}")
PY
[ -f "$tmp/out/run-failures" ] && sed 's/^/warning: /' "$tmp/out/run-failures" >&2
for f in "$tmp"/out/bench_*; do
  [ -e "$f" ] || continue
  if grep -q 'MISMATCH\|bit-identical: NO\|exited [1-9]' "$f"; then echo "warning: $(basename "$f"): $(grep -m1 'MISMATCH\|NO\|exited' "$f")" >&2; fi
done
