#!/usr/bin/env python3
"""Local identifiability of the 19 ASM1 parameters from the 12 Table 6 sensors
(docs/bsm1-identification.md, "Identifiability").

  bsm1_sensitivity.py run --out DIR [--h H] [--jobs N] [--cicada BIN]
      Runs configs/bsm1_sensitivity.json (28 days, the identification month) at the nominal
      parameters and at each of the 19 parameters times (1 - H) and (1 + H) (--set), 39 runs.
  bsm1_sensitivity.py analyse DIR [--windows 1,7,14,28] [--levels 1e-6,1e-4]
      The sensitivity matrix S of each fitting window [0, D] d: one row per (sample k, sensor i),
      one column per parameter j,
          S[(k,i), j] = (y_i(t_k; p_j (1+H)) - y_i(t_k; p_j (1-H))) / (2 H) / sigma_i / sqrt(M n),
      sigma_i the standard deviation of sensor i over the data file (data_fit's `variance`
      normalisation), M samples, n = 12 sensors. Then J(p_nom (1 + delta)) ~ |S delta|^2 for small
      relative changes delta: the singular values s_k of S say how much J rises along each
      direction v_k, and a fit that reaches J* pins v_k to within sqrt(J*) / s_k. Writes
      DIR/sensitivity.md (singular values, the weakest directions, the per-parameter extent of
      the J* ellipsoid sqrt(J* (S^T S)^-1_jj)) and DIR/singular_values.csv.

Run from the repository root. Exit 2 on bad input, 1 when a run fails.
"""
import argparse
import subprocess
import concurrent.futures
import csv
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from script_support import InputError, RunFailed, run_command  # noqa: E402

sys.dont_write_bytecode = True
REPO = Path(__file__).resolve().parent.parent
CONFIG = REPO / "configs" / "bsm1_sensitivity.json"
TABLE6 = REPO / "configs" / "bsm1_table6.json"
DEFAULT_CICADA = REPO / "build" / "bin" / "cicada"


def parameters():
    """The 19 identified parameters, in Table 6's order (plant.X names)."""
    return json.loads(TABLE6.read_text())["task"]["tunables"]["only"]


def run_one(cicada, out, sets):
    cmd = [str(cicada), "run", str(CONFIG), "--out", str(out), "--quiet", "--threads", "1"]
    for name, v in sets.items():
        cmd += ["--set", f"components.{name.replace('.', '.params.', 1)}={v!r}"]
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    if r.returncode != 0:
        raise RunFailed(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
    return out


def nominal_values(run):
    c = json.loads((run / "config.resolved.json").read_text())
    return {p: float(c["components"]["plant"]["params"][p.split(".", 1)[1]]) for p in parameters()}


def cmd_run(a):
    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    nominal = nominal_values(run_one(a.cicada, out / "nominal", {}))
    jobs = [(f"{p.split('.', 1)[1]}_{tag}", {p: nominal[p] * (1 + s * a.h)})
            for p in parameters() for tag, s in (("minus", -1), ("plus", 1))]
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        list(pool.map(lambda j: run_one(a.cicada, out / j[0], j[1]), jobs))
    (out / "sensitivity_runs.json").write_text(json.dumps({"h": a.h, "nominal": nominal}, indent=1) + "\n")
    print(f"{len(jobs) + 1} runs in {out}")


def read_series(run):
    """(times, sensors [rows x 12], final J) of a run's timeseries.csv."""
    with open(run / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    cols = [i for i, h in enumerate(header) if h.startswith("plant.sensors")]
    if len(cols) != 12:
        raise InputError(f"{run / 'timeseries.csv'}: {len(cols)} plant.sensors columns, expected 12")
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return data[:, 0], data[:, cols], data


def data_sigma(config):
    """Standard deviation (population) of each fitted column over the data file, as data_fit's
    `variance` normalisation computes it."""
    fit = config["components"]["fit"]["params"]
    names = [s.strip() for s in fit["columns"].split(",")]
    with open(REPO / fit["file"], newline="") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    header = rows[0]
    d = np.array([[float(r[header.index(n)]) for n in names] for r in rows[1:]])
    return d.std(axis=0)


def sensitivity(out, h, nominal, window, sigma):
    t, _, _ = read_series(out / "nominal")
    keep = t <= window + 1e-9
    cols = []
    for p in parameters():
        short = p.split(".", 1)[1]
        _, ym, _ = read_series(out / f"{short}_minus")
        _, yp, _ = read_series(out / f"{short}_plus")
        cols.append(((yp - ym)[keep] / (2 * h) / sigma).ravel())
    s = np.array(cols).T
    return s / np.sqrt(s.shape[0]), int(keep.sum())


def cmd_analyse(a):
    out = Path(a.dir).resolve()
    meta = json.loads((out / "sensitivity_runs.json").read_text())
    h, nominal = meta["h"], meta["nominal"]
    sigma = data_sigma(json.loads(CONFIG.read_text()))
    names = [p.split(".", 1)[1] for p in parameters()]
    windows = [float(w) for w in a.windows.split(",")]
    levels = [float(x) for x in a.levels.split(",")]
    lines = [f"Sensitivity of the 12 sensors (variance-normalised, data_fit's J) to relative changes of the 19 "
             f"parameters at nominal; central differences, h = {h:g}, rtol 1e-9. J(p (1 + delta)) ~ |S delta|^2.\n"]
    sv_rows = []
    for w in windows:
        s, m = sensitivity(out, h, nominal, w, sigma)
        u, sv, vt = np.linalg.svd(s, full_matrices=False)
        sv_rows.append([w] + list(sv))
        col = np.linalg.norm(s, axis=0)
        cov = np.linalg.pinv(s.T @ s)
        lines.append(f"### Window days 0-{w:g} ({m} samples x 12 sensors)\n")
        lines.append(f"Singular values: largest {sv[0]:.3g}, smallest {sv[-1]:.3g}, condition {sv[0] / sv[-1]:.3g}.\n")
        lines.append("| k | s_k | J rise for a 1 % move along v_k | v_k's largest components |")
        lines.append("|---|---|---|---|")
        for k in range(len(sv)):
            order = np.argsort(-np.abs(vt[k]))[:4]
            comp = ", ".join(f"{vt[k][j]:+.2f} {names[j]}" for j in order)
            lines.append(f"| {k + 1} | {sv[k]:.3g} | {(0.01 * sv[k]) ** 2:.2g} | {comp} |")
        lines.append("")
        head = " | ".join(f"J* = {x:g}: ellipsoid extent" for x in levels)
        lines.append(f"| parameter | |S_j| (alone) | {head} |")
        lines.append("|---|---|" + "---|" * len(levels))
        for j, n in enumerate(names):
            ext = " | ".join(f"{100 * np.sqrt(x * cov[j, j]):.3g} %" for x in levels)
            lines.append(f"| {n} | {col[j]:.3g} | {ext} |")
        lines.append("")
    (out / "sensitivity.md").write_text("\n".join(lines) + "\n")
    with open(out / "singular_values.csv", "w", newline="") as f:
        wr = csv.writer(f, lineterminator="\n")
        wr.writerow(["window_days"] + [f"s{k + 1}" for k in range(len(names))])
        wr.writerows([[repr(x) for x in r] for r in sv_rows])
    print("\n".join(lines))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--out", required=True)
    r.add_argument("--h", type=float, default=0.01)
    r.add_argument("--jobs", type=int, default=1)
    r.add_argument("--cicada", default=str(DEFAULT_CICADA))
    an = sub.add_parser("analyse")
    an.add_argument("dir")
    an.add_argument("--windows", default="1,7,14,28")
    an.add_argument("--levels", default="1e-6,1e-4")
    a = p.parse_args()
    return run_command({"run": cmd_run, "analyse": cmd_analyse}[a.cmd], a)


if __name__ == "__main__":
    sys.exit(main())
