#!/usr/bin/env python3
"""Issue 28's protocol: the adaptive ASFM-NMPC of the CSTR over 10 pre-training seeds.

For each seed S in 1..10 (fixed before any run was looked at): 50 pre-training samples
(configs/cstr_pretrain_data.json with the coolant's seed S), the offline SFM networks fitted on
them (configs/cstr_fit_ca.json, cstr_fit_t.json), and three NMPC runs of 300 s from cA = 0.1:
  adaptive  configs/nmpc_cstr_asfm_adaptive.json (own universe, affine tail, offset-free), or the
            config given by --config (nmpc_cstr_asfm_gradual.json: the same with reference_filter)
  offline   configs/nmpc_cstr_offline.json with the seed's fitted networks
plus the true-model NMPC once (configs/nmpc_cstr_true.json). A run succeeds when
|cA - 0.4| <= 0.01 at every sample from 60 s to 300 s. MAE as cicada's metric: samples after t0
(docs/experiments.md), over the first 100 s and 200 s.

    scripts/nmpc_cstr_seeds.py [--cicada build/bin/cicada] [--work runs/nmpc_cstr_seeds] [--seeds 1..10]
        [--config configs/nmpc_cstr_asfm_adaptive.json] [--set KEY=VALUE ...]   (extra --set for the adaptive runs)
        [--compare-set KEY=VALUE ...]   (extra --set for the true and offline runs, e.g. the same reference_rate)
Prints a markdown table (docs/results/tables_18_22_nmpc.md, "Issue 28"). Run from the repository root.
"""
import argparse
import csv
import json
import os
import subprocess
import sys


def run(cicada, config, out, sets):
    cmd = [cicada, "run", config, "--out", out]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stderr}")


def cut(src, cols, dst):
    with open(src) as f:
        rows = list(csv.DictReader(f))
    with open(dst, "w") as f:
        f.write(",".join(cols) + "\n")
        for r in rows:
            f.write(",".join(r[c] for c in cols) + "\n")


def series(out):
    with open(os.path.join(out, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    tcol = next(c for c in rows[0] if c.startswith("t"))
    ccol = next(c for c in rows[0] if c.startswith("plant.cA"))
    return [(float(r[tcol]), float(r[ccol])) for r in rows]


def figures(out):
    s = series(out)
    after = lambda t_end: [abs(0.4 - c) for t, c in s[1:] if t <= t_end + 1e-9]
    held = all(abs(c - 0.4) <= 0.01 for t, c in s if 60.0 - 1e-9 <= t <= 300.0 + 1e-9)
    with open(os.path.join(out, "timeseries.csv")) as f:
        last = list(csv.DictReader(f))[-1]
    fails = float(next(v for k, v in last.items() if k.startswith("ctrl.failures")))
    return {"mae100": sum(after(100)) / len(after(100)), "mae200": sum(after(200)) / len(after(200)),
            "held": held and s[-1][0] >= 300.0 - 1e-9, "end": s[-1][1], "failures": int(fails)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cicada", default="build/bin/cicada")
    ap.add_argument("--work", default="runs/nmpc_cstr_seeds")
    ap.add_argument("--seeds", default="1..10")
    ap.add_argument("--config", default="configs/nmpc_cstr_asfm_adaptive.json")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--compare-set", action="append", default=[])
    ap.add_argument("--skip-offline", action="store_true")
    a = ap.parse_args()
    lo, hi = (int(v) for v in a.seeds.split(".."))
    w = os.path.abspath(a.work)
    os.makedirs(w, exist_ok=True)
    t300 = "simulation.t_end=300"
    run(a.cicada, "configs/nmpc_cstr_true.json", f"{w}/true", [t300] + a.compare_set)
    true = figures(f"{w}/true")
    reg = ["Tj_prev.y []", "cA_prev.y []", "T_prev.y []"]
    rows = []
    for seed in range(lo, hi + 1):
        pre = f"{w}/pre_{seed}"
        run(a.cicada, "configs/cstr_pretrain_data.json", pre, [f"components.coolant.params.seed={seed}"])
        ts = f"{pre}/timeseries.csv"
        cut(ts, reg + ["plant.cA [mol/l]"], f"{pre}/ca.csv")
        cut(ts, reg + ["plant.T [K]"], f"{pre}/t.csv")
        models = "components.ctrl.models"
        ad = [f"{models}.m0.params.initial_data=\"{pre}/ca.csv\"", f"{models}.m1.params.initial_data=\"{pre}/t.csv\""]
        run(a.cicada, a.config, f"{w}/adaptive_{seed}", ad + a.set)
        row = {"seed": seed, "adaptive": figures(f"{w}/adaptive_{seed}")}
        if not a.skip_offline:
            for out, cfg in (("ca", "cstr_fit_ca"), ("t", "cstr_fit_t")):
                run(a.cicada, f"configs/{cfg}.json", f"{w}/fit_{out}_{seed}", [f"task.data=\"{ts}\""])
            off = [f"{models}.m0.params.file=\"{w}/fit_ca_{seed}/model.json\"",
                   f"{models}.m1.params.file=\"{w}/fit_t_{seed}/model.json\"", t300]
            run(a.cicada, "configs/nmpc_cstr_offline.json", f"{w}/offline_{seed}", off + a.compare_set)
            row["offline"] = figures(f"{w}/offline_{seed}")
        rows.append(row)
        print(json.dumps(row), file=sys.stderr, flush=True)
    print("| seed | adaptive MAE 100 s | adaptive MAE 200 s | held 0.4 ± 0.01, 60–300 s | cA at 300 s | failed solves "
          "| offline MAE 100 s | offline MAE 200 s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        ad, off = r["adaptive"], r.get("offline")
        o = f"{off['mae100']:.4f} | {off['mae200']:.4f}" if off else "— | —"
        print(f"| {r['seed']} | {ad['mae100']:.4f} | {ad['mae200']:.4f} | {'yes' if ad['held'] else 'no'} | "
              f"{ad['end']:.4f} | {ad['failures']} | {o} |")
    n = sum(r["adaptive"]["held"] for r in rows)
    print(f"| true model | {true['mae100']:.4f} | {true['mae200']:.4f} | {'yes' if true['held'] else 'no'} | "
          f"{true['end']:.4f} | {true['failures']} | | |")
    print(f"\nheld: {n} of {len(rows)}")


if __name__ == "__main__":
    main()
