#!/usr/bin/env python3
"""Figures 29-39 of the thesis (section 6.3.4, Tables 18 and 22) from NMPC run folders.

  nmpc_plots.py narx --true RUN --asfm RUN --offline RUN --out DIR
      Figs. 29-33: one-step predictions of the ASFM and offline networks against the plant's
      output (29), the closed loop (30), the input (31), the ASFM's (32) and the offline
      network's (33) a-priori RMSE and centres against the sample.
  nmpc_plots.py cstr --true RUN --asfm RUN --offline RUN --out DIR
      Figs. 34-39: predictions of cA (34) and T (35), closed loop (36), input (37), RMSE of the
      cA model and centres, ASFM (38) and offline (39).

RUN: a folder written by `cicada run configs/nmpc_<plant>_<model>.json --out RUN` (its
timeseries.csv must hold the signals the configs log: ctrl.u, ctrl.yhat, ctrl.m0.rmse,
ctrl.m0.centres and the plant's outputs). Writes DIR/nmpc_fig<N>_<what>.png, each with its .gp.
--suffix S appends S to every file name (for a variant run in place of one of the three).
ctrl.yhat at t_k is the models' prediction of y(k+1) made at k along the applied u(k); it is
drawn at t_{k+1}, beside the measurement it predicts. Exit 2 on bad input, 1 if gnuplot fails.
"""
import argparse
import csv
import sys
from pathlib import Path

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, str(Path(__file__).resolve().parent))
from script_support import InputError, run_command  # noqa: E402
import script_support  # noqa: E402

SUFFIX = [""]  # --suffix, set by command()


def gnuplot(out, name, script):
    """script_support.gnuplot with --suffix appended to the figure's .gp and .png names."""
    script = script.replace(f"'{name}.png'", f"'{name}{SUFFIX[0]}.png'")
    if SUFFIX[0]:
        script = script.replace('"Fig. ', f'"[variant {SUFFIX[0].strip("_")}] Fig. ')
    script_support.gnuplot(out, name + SUFFIX[0], script)

COLOURS = {"true": "#000000", "asfm": "#d62728", "offline": "#1f77b4"}
LABELS = {"true": "true-model NMPC", "asfm": "ASFM-NMPC", "offline": "offline-RBF NMPC"}
# Per plant: the tracked output's column, its label, the input's label, the x axis, and the
# output columns of ctrl.yhat with their plant columns, figure numbers and names.
PLANTS = {
    "narx": {
        "y": "plant.y", "ylabel": "y", "ulabel": "u", "x": "sample k",
        "predictions": [(29, "predictions", "y", "plant.y", "ctrl.yhat")],
        "figs": {"loop": 30, "input": 31, "asfm": 32, "offline": 33},
        "title": "NARX, Table 18",
    },
    "cstr": {
        "y": "plant.cA", "ylabel": "c_A [mol/l]", "ulabel": "T_j [K]", "x": "t [s]",
        "predictions": [(34, "predictions_cA", "c_A [mol/l]", "plant.cA", "ctrl.yhat[0]"),
                        (35, "predictions_T", "T [K]", "plant.T", "ctrl.yhat[1]")],
        "figs": {"loop": 36, "input": 37, "asfm": 38, "offline": 39},
        "title": "CSTR, Table 22",
    },
}


class Run:
    """A run folder's timeseries.csv: columns found by signal name (the unit suffix ignored)."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.csv = self.folder / "timeseries.csv"
        if not self.csv.is_file():
            raise InputError(f"{self.csv}: no such file (run the config with --out {self.folder} first)")
        with open(self.csv, newline="") as f:
            self.header = next(csv.reader(f), None)
        if not self.header:
            raise InputError(f"{self.csv}: empty")
        self.names = [h.split(" [")[0].strip() for h in self.header]

    def column(self, name):
        """1-based column of a signal, for gnuplot's `using`."""
        if name not in self.names:
            raise InputError(f"{self.csv}: no column '{name}' (has {', '.join(self.names)}); "
                             "does the config log it (simulation.log)?")
        return self.names.index(name) + 1

    def time_range(self):
        """[t0, t_end] of the table, for gnuplot's xrange."""
        with open(self.csv, newline="") as f:
            rows = [r for r in csv.reader(f)][1:]
        if len(rows) < 2:
            raise InputError(f"{self.csv}: fewer than two rows of numbers")
        return f"[{float(rows[0][0]):g}:{float(rows[-1][0]):g}]"

    def sample_time(self):
        """t_1 - t_0 of the table: the controller's sample period in these configs."""
        with open(self.csv, newline="") as f:
            rows = csv.reader(f)
            next(rows)
            try:
                t0, t1 = float(next(rows)[0]), float(next(rows)[0])
            except (StopIteration, ValueError, IndexError):
                raise InputError(f"{self.csv}: fewer than two rows of numbers") from None
        return t1 - t0

    def path(self):
        return str(self.csv.resolve())


def header(png, title, xlabel, ylabel, xrange, key="top right", size="900,480"):
    return f"""set terminal pngcairo size {size} noenhanced
set xrange {xrange}
set offsets 0, 0, graph 0.05, graph 0.05
set output '{png}'
set datafile separator ','
set title "{title}"
set xlabel '{xlabel}'
set ylabel '{ylabel}'
set grid
set key {key} {"" if key.startswith("below") else "box opaque"}
"""


def fig_predictions(out, plant, p, runs, fig, name, label, ycol, hcol):
    """Measured output against the one-step prediction made one sample before, ASFM and offline."""
    panels = []
    for model in ("asfm", "offline"):
        r = runs[model]
        y, h = r.column(ycol), r.column(hcol)
        panels.append(f"""set title "{LABELS[model]}: measured and predicted one step ahead"
plot '{r.path()}' every ::1 using 1:{y} with lines lw 2 lc rgb '#000000' title 'plant (measured)', \\
     '' every ::1 using ($1 + ts):{h} with lines lw 1.5 dt 2 lc rgb '{COLOURS[model]}' title '{model} network prediction'
""")
    ts = runs["asfm"].sample_time()
    script = f"""set terminal pngcairo size 900,720 noenhanced
set output 'nmpc_fig{fig}_{plant}_{name}.png'
set datafile separator ','
set xrange XRANGE
set offsets 0, 0, graph 0.05, graph 0.05
set multiplot layout 2,1 title "Fig. {fig}, {p['title']}: RBF network predictions of {label}, ASFM and offline SFM"
set grid
set key top right box opaque
set xlabel '{p['x']}'
set ylabel '{label}'
ts = {ts}
{''.join(panels)}unset multiplot
""".replace("XRANGE", runs["asfm"].time_range())
    gnuplot(out, f"nmpc_fig{fig}_{plant}_{name}", script)


def fig_loop(out, plant, p, runs):
    fig = p["figs"]["loop"]
    ref = runs["true"].column("setpoint.r" if plant == "cstr" else "reference.r")
    lines = []
    for model in ("true", "asfm", "offline"):
        r = runs[model]
        lines.append(f"'{r.path()}' using 1:{r.column(p['y'])} with lines lw 1.5 lc rgb '{COLOURS[model]}' title '{LABELS[model]}'")
    # The reference last, dashed on top: the true-model loop lies on it.
    lines.append(f"'{runs['true'].path()}' using 1:{ref} with lines lw 2 dt 2 lc rgb '#2ca02c' title 'reference'")
    script = header(f"nmpc_fig{fig}_{plant}_closed_loop.png",
                    f"Fig. {fig}, {p['title']}: closed loop, {p['ylabel']} against the reference",
                    p["x"], p["ylabel"], runs["true"].time_range(), key="below horizontal",
                    size="900,520") + "plot " + ", \\\n     ".join(lines) + "\n"
    gnuplot(out, f"nmpc_fig{fig}_{plant}_closed_loop", script)


def fig_input(out, plant, p, runs):
    fig = p["figs"]["input"]
    lines = []
    for model in ("asfm", "offline", "true"):
        r = runs[model]
        width = "2" if model == "asfm" else "1"
        lines.append(f"'{r.path()}' using 1:{r.column('ctrl.u')} with steps lw {width} lc rgb '{COLOURS[model]}' title '{LABELS[model]}'")
    script = header(f"nmpc_fig{fig}_{plant}_input.png",
                    f"Fig. {fig}, {p['title']}: controller input {p['ulabel']}", p["x"], p["ulabel"],
                    runs["true"].time_range(), key="below horizontal", size="900,520") + \
        "plot " + ", \\\n     ".join(lines) + "\n"
    gnuplot(out, f"nmpc_fig{fig}_{plant}_input", script)


def fig_model_state(out, plant, p, runs, model):
    """A-priori one-step RMSE of slot m0 (the tracked output's model) and its centres."""
    fig = p["figs"][model]
    r = runs[model]
    rmse, cen = r.column("ctrl.m0.rmse"), r.column("ctrl.m0.centres")
    what = "ASFM (online)" if model == "asfm" else "offline SFM"
    unit = p["ylabel"]
    script = f"""set terminal pngcairo size 900,640 noenhanced
set output 'nmpc_fig{fig}_{plant}_{model}_rmse_centres.png'
set datafile separator ','
set xrange XRANGE
set offsets 0, 0, graph 0.05, 0
set yrange [0:*]
set multiplot layout 2,1 title "Fig. {fig}, {p['title']}: {what} network of {unit}: RMSE and hidden-layer size"
set grid
set key top right box opaque
set xlabel '{p['x']}'
set ylabel 'a-priori one-step RMSE, {unit}'
plot '{r.path()}' using 1:{rmse} with lines lw 1.5 lc rgb '{COLOURS[model]}' title 'running RMSE since the start'
set ylabel 'centres'
plot '{r.path()}' using 1:{cen} with steps lw 1.5 lc rgb '{COLOURS[model]}' title 'number of centres'
unset multiplot
""".replace("XRANGE", r.time_range())
    gnuplot(out, f"nmpc_fig{fig}_{plant}_{model}_rmse_centres", script)


def command(a):
    p = PLANTS[a.plant]
    SUFFIX[0] = a.suffix
    runs = {m: Run(getattr(a, m)) for m in ("true", "asfm", "offline")}
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    for fig, name, label, ycol, hcol in p["predictions"]:
        fig_predictions(out, a.plant, p, runs, fig, name, label, ycol, hcol)
    fig_loop(out, a.plant, p, runs)
    fig_input(out, a.plant, p, runs)
    for model in ("asfm", "offline"):
        fig_model_state(out, a.plant, p, runs, model)
    print(f"wrote the figures of {a.plant} into {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("plant", choices=sorted(PLANTS))
    for m in ("true", "asfm", "offline"):
        ap.add_argument(f"--{m}", required=True, metavar="RUN", help=f"run folder of configs/nmpc_<plant>_{m}.json")
    ap.add_argument("--out", required=True, metavar="DIR")
    ap.add_argument("--suffix", default="", help="appended to every file name, e.g. _excited")
    return run_command(command, ap.parse_args())


if __name__ == "__main__":
    sys.exit(main())
