#!/usr/bin/env python3
"""Recovery of the 19 nominal ASM1 parameters from noise-free BSM1 data: a swarm, then local
refinement (docs/bsm1-identification.md, "Recovery protocol").

  bsm1_recover.py run --out DIR [--config C] [--rounds R] [--refine-evals N] [--cicada BIN]
      1. swarm: runs C (default configs/bsm1_recover.json) as it is (a CPSO tune over the +-50 % box on the
         fitting window the config sets) into DIR/swarm.
      2. R refinement rounds: the same experiment with the nlopt optimizer (LN_BOBYQA, N
         evaluations). The nlopt plugin starts at the centre of its box and takes no start point,
         so each round's box is centred at the previous round's best: half-width 50 % of nominal,
         less where a declared cap of the plant (Y_H <= 0.95, eta_g, eta_h <= 1, every
         parameter >= 0.2 x nominal) is nearer. The refinement may therefore leave the swarm's
         +-50 % box, never the plant's declared range. Written as DIR/refine-k/config.json.
      3. the result: DIR/recovery.md and .csv, each stage's J and each parameter against nominal.
  bsm1_recover.py lm DIR [--iterations N] [--jobs J] [--cicada BIN]
      4. scipy's least_squares (trust-region reflective, "trf", inside the declared bounds: 0.2 x
         nominal to 2 x nominal or a cap) from the last stage's best (the nlopt rounds converge
         slowly on this ill-conditioned least-squares J), in coordinates relative to that start.
         Residuals (the normalised sensor errors, whose J is data_fit's, checked against the
         logged fit.J) from runs at the fit's own rtol 1e-6; the Jacobian by forward differences
         (h = 1 % of each parameter, 19 + 1 runs of the window at rtol 1e-9 through the CLI,
         configs/bsm1_sensitivity.json, the columns in parallel over --jobs). N is the budget of
         residual evaluations (least_squares' max_nfev); it also stops when a step lowers J by
         less than 0.1 % (ftol 1e-3). DIR/lm/trace.csv: each evaluation's J and the runs so far.
         Appended to DIR/recovery.md as the last stage.
  bsm1_recover.py validate DIR [--days D] [--cicada BIN]
      J of the final parameters on the validation part (configs/bsm1_identify_validate.json,
      the first D days after day 28), with the nominal J beside it; appended to DIR/recovery.md.

Run from the repository root, after scripts/bsm1_identify.py data. Exit 2 on bad input, 1 when a
run fails.
"""
import argparse
import concurrent.futures
import copy
import csv
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from script_support import RunFailed, run_command  # noqa: E402
from bsm1_identify import read_json, run_cicada, set_args, final_j, VALIDATE_CONFIG, SPLIT_DAY  # noqa: E402

sys.dont_write_bytecode = True
REPO = Path(__file__).resolve().parent.parent
CONFIG = REPO / "configs" / "bsm1_recover.json"
DEFAULT_CICADA = REPO / "build" / "bin" / "cicada"
CAPS = {"plant.Y_H": 0.95, "plant.eta_g": 1.0, "plant.eta_h": 1.0}  # the plant's declared upper caps


def refine_box(best, nominal):
    """A box centred at `best` (nlopt starts at the centre), half-width 50 % of nominal, cut where
    a declared bound (0.2 x nominal below, 2 x nominal or a cap above) is nearer."""
    box = {}
    for p, x in best.items():
        lo, hi = 0.2 * nominal[p], min(2 * nominal[p], CAPS.get(p, float("inf")))
        w = min(0.5 * nominal[p], x - lo, hi - x)
        w = max(w, 1e-3 * nominal[p])  # at a cap: a thin box just inside it
        box[p] = [max(lo, x - w), min(hi, x + w)]
    return box


def refine_config(base, box, evaluations, k):
    c = copy.deepcopy(base)
    c["name"] = f"{base['name']}_refine{k}"
    t = c["task"]
    t["optimizer"] = {"type": "nlopt", "params": {"algorithm": "LN_BOBYQA", "max_evaluations": evaluations,
                                                 "xtol_rel": 1e-7}}
    t["max_evaluations"] = evaluations
    t["threads"] = 1
    t["tunables"] = {"only": base["task"]["tunables"]["only"], "bounds": box}
    return c


def stage_result(run):
    m = read_json(run / "metrics.json")
    return m["best_fitness"], m["best_parameters_flat"], m["evaluations"]


def nominal_values(run, names):
    c = read_json(run / "config.resolved.json")
    return {p: float(c["components"]["plant"]["params"][p.split(".", 1)[1]]) for p in names}


def cmd_run(a):
    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    config = Path(a.config).resolve()
    base = read_json(config)
    names = base["task"]["tunables"]["only"]
    stages = []
    t0 = time.time()
    run_cicada(a.cicada, config, out / "swarm", "--threads", str(a.threads))
    nominal = nominal_values(out / "swarm", names)
    stages.append(("swarm (CPSO)",) + stage_result(out / "swarm"))
    for k in range(1, a.rounds + 1):
        folder = out / f"refine-{k}"
        folder.mkdir(exist_ok=True)
        cfg = refine_config(base, refine_box(stages[-1][2], nominal), a.refine_evals, k)
        (folder / "config.json").write_text(json.dumps(cfg, indent=1) + "\n")
        run_cicada(a.cicada, folder / "config.json", folder / "run")
        j, p, e = stage_result(folder / "run")
        if j > stages[-1][1]:  # BOBYQA's first point is the centre, so this should not happen
            print(f"note: round {k} ended at J = {j:.3g}, above the previous {stages[-1][1]:.3g}; keeping the previous")
            j, p = stages[-1][1], stages[-1][2]
        stages.append((f"refinement {k} (BOBYQA)", j, p, e))
    write_result(out, stages, nominal, time.time() - t0)


def write_result(out, stages, nominal, wall, what="of the whole protocol"):
    names = list(nominal)
    lines = ["| stage | evaluations | J (fit window) | median / max parameter error |", "|---|---|---|---|"]
    for s, j, p, e in stages:
        errs = sorted(abs(p[n] / nominal[n] - 1) for n in names)
        lines.append(f"| {s} | {e} | {j:.3g} | {100 * errs[len(errs) // 2]:.2f} % / {100 * errs[-1]:.2f} % |")
    lines += ["", "| parameter | nominal | " + " | ".join(s for s, *_ in stages) + " |",
              "|---|---|" + "---|" * len(stages)]
    for n in names:
        cells = [f"{p[n]:.5g} ({100 * (p[n] / nominal[n] - 1):+.2f} %)" for _, _, p, _ in stages]
        lines.append(f"| {n.split('.', 1)[1]} | {nominal[n]:g} | " + " | ".join(cells) + " |")
    lines.append(f"\nWall time {what}: {wall:.0f} s.")
    (out / "recovery.md").write_text("\n".join(lines) + "\n")
    with open(out / "recovery.csv", "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["parameter", "nominal"] + [s for s, *_ in stages])
        for n in names:
            w.writerow([n, repr(nominal[n])] + [repr(p[n]) for _, _, p, _ in stages])
    (out / "final_parameters.json").write_text(json.dumps(stages[-1][2], indent=1) + "\n")
    print("\n".join(lines))


def cmd_validate(a):
    out = Path(a.dir).resolve()
    params = read_json(out / "final_parameters.json")
    window = ["--set", f"simulation.t_end={SPLIT_DAY + a.days!r}"] if a.days else []
    rows = []
    for name, p in (("nominal", {}), ("recovered", params)):
        run = run_cicada(a.cicada, VALIDATE_CONFIG, out / f"validation-{name}", *window, *set_args(p))
        rows.append((name,) + final_j(run))
    text = "\n".join(f"- validation J ({name}, days {SPLIT_DAY:g}-{SPLIT_DAY + (a.days or 28):g}, {n} rows): {j:.3g}"
                     for name, j, n in rows)
    with open(out / "recovery.md", "a") as f:
        f.write("\n" + text + "\n")
    print(text)


# ---------------------------------------------------------------- least squares (scipy)

SENS_CONFIG = REPO / "configs" / "bsm1_sensitivity.json"


def stages_so_far(out):
    """(name, J, parameters, evaluations) of DIR's swarm and refinement rounds, in order."""
    stages = [("swarm (CPSO)",) + stage_result(out / "swarm")]
    k = 1
    while (out / f"refine-{k}" / "run" / "metrics.json").exists():
        j, p, e = stage_result(out / f"refine-{k}" / "run")
        if j > stages[-1][1]:
            j, p = stages[-1][1], stages[-1][2]
        stages.append((f"refinement {k} (BOBYQA)", j, p, e))
        k += 1
    return stages


class Window:
    """The fitting window's data, scales and simulations (through the CLI)."""

    def __init__(self, cicada, work, t_end):
        import numpy as np
        self.np, self.cicada, self.work, self.t_end = np, cicada, work, t_end
        config = read_json(SENS_CONFIG)
        fit = config["components"]["fit"]["params"]
        names = [c.strip() for c in fit["columns"].split(",")]
        with open(REPO / fit["file"], newline="") as f:
            rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
        d = np.array([[float(r[rows[0].index(n)]) for n in ["t"] + names] for r in rows[1:]])
        self.sigma = d[:, 1:].std(axis=0)  # data_fit's variance normalisation: all rows of the file
        self.data = d[d[:, 0] <= t_end + 1e-9]
        self.runs = 0

    def sensors(self, params, rtol, tag):
        out = self.work / tag
        run_cicada(self.cicada, SENS_CONFIG, out, "--threads", "1", "--set", f"simulation.t_end={self.t_end!r}",
                   "--set", f"simulation.rtol={rtol!r}", *set_args(params))
        self.runs += 1
        with open(out / "timeseries.csv", newline="") as f:
            rows = list(csv.reader(f))
        cols = [i for i, h in enumerate(rows[0]) if h.startswith("plant.sensors")]
        self.fit_j = float(rows[-1][next(i for i, h in enumerate(rows[0]) if h.startswith("fit.J"))])
        y = self.np.array([[float(r[0])] + [float(r[i]) for i in cols] for r in rows[1:]])
        if y.shape[0] != self.data.shape[0] or self.np.abs(y[:, 0] - self.data[:, 0]).max() > 1e-6:
            raise RunFailed(f"{out}: the log's samples do not line up with the data's ({y.shape[0]} against {self.data.shape[0]})")
        return y[:, 1:]

    def residual(self, y):
        r = ((y - self.data[:, 1:]) / self.sigma).ravel()
        return r / self.np.sqrt(r.size)


def lm_fit(w, start, nominal, iterations, jobs, h=0.01):
    """scipy's least_squares (trf, bounded) on the normalised residuals, in coordinates relative to
    `start` (x = p / start, so a step of h in x is h of the parameter). Returns (J, parameters, trace)
    with one trace row per residual evaluation: (evaluation, J, simulations so far)."""
    from scipy.optimize import least_squares
    np = w.np
    names = list(start)
    s = np.array([start[n] for n in names])
    lo = np.array([0.2 * nominal[n] for n in names]) / s
    hi = np.array([min(2 * nominal[n], CAPS.get(n, float("inf"))) for n in names]) / s
    params = lambda x: {n: float(v) for n, v in zip(names, s * x)}  # noqa: E731
    trace = []

    def fun(x):
        r = w.residual(w.sensors(params(x), 1e-6, "loose"))
        j = float(r @ r)
        if abs(j - w.fit_j) > 1e-6 * w.fit_j:  # the script's J must be data_fit's
            raise RunFailed(f"the residuals give J = {j!r}, data_fit {w.fit_j!r}: the script does not compute the fit's J")
        trace.append((len(trace) + 1, j, w.runs))
        print(f"least_squares evaluation {len(trace)}: J = {j:.4g} ({w.runs} runs)", flush=True)
        return r

    def jac(x):
        p = params(x)
        base = w.sensors(p, 1e-9, "tight-base")

        def column(i):
            step = h if x[i] * (1 + h) <= hi[i] else -h  # backwards at a cap
            q = dict(p)
            q[names[i]] = p[names[i]] * (1 + step)
            dy = (w.sensors(q, 1e-9, f"tight-{names[i]}") - base) / w.sigma
            return dy.ravel() / np.sqrt(base.size) / (step * x[i])

        with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
            return np.array(list(pool.map(column, range(len(names))))).T

    x0 = np.clip(np.ones(len(names)), lo, hi)
    res = least_squares(fun, x0, jac=jac, bounds=(lo, hi), method="trf", x_scale=1.0, ftol=1e-3,
                        max_nfev=iterations)
    return float(res.fun @ res.fun), params(res.x), trace


def cmd_lm(a):
    out = Path(a.dir).resolve()
    stages = stages_so_far(out)
    base = read_json(out / "swarm" / "config.resolved.json")
    nominal = nominal_values(out / "swarm", list(stages[-1][2]))
    work = out / "lm"
    work.mkdir(exist_ok=True)
    t0 = time.time()
    w = Window(a.cicada, work, float(base["simulation"]["t_end"]))
    j, p, trace = lm_fit(w, stages[-1][2], nominal, a.iterations, a.jobs)
    with open(work / "trace.csv", "w", newline="") as f:
        wr = csv.writer(f, lineterminator="\n")
        wr.writerow(["iteration", "J", "simulations"])
        wr.writerows(trace)
    stages.append(("least_squares (trf)", j, p, w.runs))
    write_result(out, stages, nominal, time.time() - t0, "of the least_squares stage")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--out", required=True)
    r.add_argument("--config", default=str(CONFIG), help="the swarm stage's tune config (default: configs/bsm1_recover.json)")
    r.add_argument("--rounds", type=int, default=2)
    r.add_argument("--refine-evals", type=int, default=400)
    r.add_argument("--threads", type=int, default=1, help="threads of the swarm stage (nlopt is sequential)")
    lm = sub.add_parser("lm")
    lm.add_argument("dir")
    lm.add_argument("--iterations", type=int, default=15)
    lm.add_argument("--jobs", type=int, default=2)
    v = sub.add_parser("validate")
    v.add_argument("dir")
    v.add_argument("--days", type=float, default=7)
    for s in (r, lm, v):
        s.add_argument("--cicada", default=str(DEFAULT_CICADA))
    a = p.parse_args()
    if getattr(a, "rounds", 1) < 0 or getattr(a, "refine_evals", 1) < 1:
        print("error: --rounds must be >= 0 and --refine-evals >= 1", file=sys.stderr)
        return 2
    return run_command({"run": cmd_run, "lm": cmd_lm, "validate": cmd_validate}[a.cmd], a)


if __name__ == "__main__":
    sys.exit(main())
