#!/usr/bin/python3
"""Parallel efficiency and messaging overhead of cicada-mpi (issue 15; docs/mpi.md, "Efficiency").

Runs, alternately and --repeat times each, these layouts of the same tune:
  1 rank x 1 thread (cicada run --threads 1); 2 ranks x 1 thread (mpirun -n 2 cicada-mpi) with
  the batches handed out as cicada-mpi chooses (auto: in chunks to whichever rank is idle, for
  evaluations this long) and forced even (static: one slice per rank, CICADA_MPI_HAND_OUT), each
  rank bound to a core (mpirun's default for 2 ranks), and auto again unbound (--bind-to none);
  1 rank x 2 threads (cicada run --threads 2); and, as the machine's own ceiling, two independent
  `cicada run --threads 1` at once, each of the whole work (no messages, no shared batches: what
  two busy cores give here; efficiency T(1)/T(pair))
for the MPC-PID quadrotor tuning (configs/quadrotor_mpc_pid_spiral_tune_cpso.json, a budget that
takes 20-40 s at one thread) and for a cheap objective (a 10-variable sphere, about a microsecond
per evaluation). Times are the tune's own wall time (metrics.json wall_time_s: the search, not
start-up or writing). Prints medians and spreads, the parallel efficiency T(1)/(2 T(2 ranks)) and
T(1)/(2 T(2 threads)) from the medians, and the same ratio per round (the runs of one round are
back to back, so they share the machine's state; their median is the steadier figure), and the
messaging overhead per evaluation and per batch:
  overhead = (T(2 ranks) - T(1) / 2) / evaluations   (what 2 ranks cost beyond half the work).
The machine's load (uptime) is printed beside the figures: other work on the cores skews them.

  scripts/bench_mpi.py [--build build] [--repeat 3] [--mpc-evaluations 4000] [--sphere-evaluations 200000]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MPI_FLAGS = ["--allow-run-as-root", "--oversubscribe", "--mca", "btl", "self,vader",
             "--mca", "btl_vader_single_copy_mechanism", "none"]
SPHERE = {
    "name": "bench_mpi_sphere",
    "components": {"f": {"type": "sphere", "params": {"dim": 10}}},
    "simulation": {"t_end": 1.0, "dt": 1.0, "log": ["f.f"]},
    "task": {"kind": "tune", "objective": {"signal": "f.f"},
             "optimizer": {"type": "pso", "params": {"swarm_size": 40, "generations": 100000}}, "seed": 1},
}


def run_once(build, layout, config, evaluations, out):
    ranks, threads, mode, bind = layout
    if mode == "pair":  # two at once; the slower one's time
        procs = [subprocess.Popen(command(build, LAYOUTS[0], config, evaluations, f"{out}_{i}"),
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for i in range(2)]
        for p in procs:
            if p.wait() != 0:
                sys.exit(f"bench_mpi: a pair run failed:\n{p.stderr.read()}")
        got = [read_metrics(f"{out}_{i}") for i in range(2)]
        return max(g[0] for g in got), got[0][1], got[0][2], got[0][3]
    cmd = command(build, layout, config, evaluations, out)
    r = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, CICADA_MPI_HAND_OUT=mode))
    if r.returncode != 0:
        sys.exit(f"bench_mpi: {' '.join(cmd)} failed ({r.returncode}):\n{r.stderr}")
    return read_metrics(out)


def read_metrics(out):
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    return m["wall_time_s"], m["evaluations"], m["batches"], m["best_fitness"]


def command(build, layout, config, evaluations, out):
    ranks, threads, mode, bind = layout
    args = ["run", config, "--out", out, "--quiet", "--threads", str(threads),
            "--set", f"task.max_evaluations={evaluations}"]
    if ranks == 1:
        cmd = [os.path.join(build, "bin", "cicada")] + args
    else:
        cmd = ["mpirun"] + MPI_FLAGS + ["--bind-to", bind, "-n", str(ranks), os.path.join(build, "bin", "cicada-mpi")] + args
    return cmd


def measure(build, name, config, evaluations, repeat, tmp):
    layouts = LAYOUTS
    times = {l: [] for l in layouts}
    best = set()
    for rep in range(repeat):  # alternately, so drifts of the machine's load hit every layout
        for l in layouts:
            t, evals, batches, fitness = run_once(build, l, config, evaluations, os.path.join(tmp, f"{name}_{'_'.join(map(str, l))}"))
            times[l].append(t)
            best.add(fitness)
            print(f"  {name} {label(l)}, run {rep + 1}: {t:.3f} s", file=sys.stderr)
    return times, evals, batches, best


def report(name, times, evals, batches, best, load):
    med = {l: statistics.median(v) for l, v in times.items()}
    spread = {l: (min(v), max(v)) for l, v in times.items()}
    print(f"\n{name}: {evals} evaluations in {batches} batches; load before: {load}")
    for l in times:
        print(f"  {label(l)}: median {med[l]:.3f} s (min {spread[l][0]:.3f}, max {spread[l][1]:.3f})")
    one = LAYOUTS[0]
    t1 = med[one]
    print(f"  one evaluation at 1 thread: {1e6 * t1 / evals:.2f} us")
    for l in LAYOUTS[1:]:
        k = 1 if l[2] == "pair" else 2  # a pair does the work twice, on two cores
        rounds = [a / (k * b) for a, b in zip(times[one], times[l])]
        print(f"  parallel efficiency, {label(l)}: T1/({k} T) = {t1 / (k * med[l]):.3f} from the medians; "
              f"per round median {statistics.median(rounds):.3f} (min {min(rounds):.3f}, max {max(rounds):.3f})")
    pair = LAYOUTS[-1]
    for l in RANKS:  # what the ranks reach of what two independent runs reach, round by round
        of = [(a / (2 * b)) / (a / c) for a, b, c in zip(times[one], times[l], times[pair])]
        print(f"  {label(l)} against the machine's ceiling: per round median {statistics.median(of):.3f} "
              f"(min {min(of):.3f}, max {max(of):.3f})")
    for l in RANKS:
        over = med[l] - t1 / 2
        print(f"  overhead of {label(l)} beyond half the work: {1e6 * over / evals:.2f} us per evaluation, "
              f"{1e6 * over / batches:.1f} us per batch")
    print(f"  same best fitness in every run: {len(best) == 1}")


# (ranks, threads, CICADA_MPI_HAND_OUT, mpirun --bind-to); the first is the baseline, the last the ceiling.
RANKS = [(2, 1, "auto", "core"), (2, 1, "static", "core"), (2, 1, "auto", "none")]
LAYOUTS = [(1, 1, "auto", "")] + RANKS + [(1, 2, "auto", ""), (1, 1, "pair", "")]


def label(layout):
    ranks, threads, mode, bind = layout
    if mode == "pair":
        return "2 independent runs at once (the machine's ceiling)"
    if ranks == 1:
        return f"1 rank x {threads} thread(s)"
    return f"{ranks} ranks x {threads} thread(s), {mode} hand-out, bound to {bind}"


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--build", default=os.path.join(ROOT, "build"))
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--mpc-evaluations", type=int, default=4000)
    p.add_argument("--sphere-evaluations", type=int, default=200000)
    p.add_argument("--skip-mpc", action="store_true", help="only the cheap objective")
    a = p.parse_args()
    if a.repeat < 1:
        sys.exit("bench_mpi: --repeat must be at least 1")
    with tempfile.TemporaryDirectory(prefix="bench_mpi_") as tmp:
        sphere = os.path.join(tmp, "sphere.json")
        with open(sphere, "w") as f:
            json.dump(SPHERE, f)
        load = uptime()
        results = [("sphere (cheap objective)", measure(a.build, "sphere", sphere, a.sphere_evaluations, a.repeat, tmp), load)]
        if not a.skip_mpc:
            mpc = os.path.join(ROOT, "configs", "quadrotor_mpc_pid_spiral_tune_cpso.json")
            load = uptime()
            results.append(("MPC-PID quadrotor tuning", measure(a.build, "mpc_pid", mpc, a.mpc_evaluations, a.repeat, tmp), load))
        for name, r, load in results:
            report(name, *r, load)
        print(f"\nload after: {uptime()}")


if __name__ == "__main__":
    main()
