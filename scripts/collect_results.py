#!/usr/bin/env python3
"""Copies the tables a compare run wrote (comparison.md and comparison_<name>.md) into a page of
docs/results/, under a header that names the config, the command, the commit, the machine and the
date. The tables are copied as the run wrote them; nothing is recomputed or edited.

    [COMMIT=abc1234] python3 scripts/collect_results.py RUN_DIR CONFIG OUT.md "Title" [notes.md]
"""
import json
import os
import platform
import subprocess
import sys


def cpu():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main():
    run_dir, config, out, title = sys.argv[1:5]
    notes = open(sys.argv[5]).read() if len(sys.argv) > 5 else ""
    resolved = json.load(open(os.path.join(run_dir, "config.resolved.json")))
    metrics = json.load(open(os.path.join(run_dir, "metrics.json")))
    # The commit the run was made at (COMMIT=... when it is not the current checkout's HEAD).
    commit = os.environ.get("COMMIT") or subprocess.run(["git", "rev-parse", "--short", "HEAD"],
                                                        capture_output=True, text=True).stdout.strip()
    parts = [f"# {title}\n",
             f"Config: [`{config}`](../../{config}). Command, from the repository root:\n",
             f"    ./build/bin/cicada run {config}\n",
             f"Commit {commit or 'unknown'}; {os.cpu_count()} cores ({cpu()}), "
             f"threads {resolved['task'].get('threads')}; master seed {resolved['task'].get('seed')}; "
             f"wall time {metrics.get('wall_time_s', metrics.get('total_wall_time_s', 0)):.0f} s.\n"]
    if notes:
        parts.append(notes.rstrip() + "\n")
    for name in sorted(os.listdir(run_dir)):
        if name.startswith("comparison") and name.endswith(".md"):
            text = open(os.path.join(run_dir, name)).read()
            # The run's own title line becomes a subsection.
            text = text.replace("# ", "## ", 1)
            parts.append(text.rstrip() + "\n")
    with open(out, "w") as f:
        f.write("\n".join(parts))
    print("wrote", out)


if __name__ == "__main__":
    main()
