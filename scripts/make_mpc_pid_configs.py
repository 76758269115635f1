#!/usr/bin/env python3
"""Writes the MPC-PID tuning and comparison configs of thesis Tables 13-15 (section 5.2) from one
place, so that the search bounds, the plant and the optimizer settings cannot drift apart between
them. Run from the repository root: python3 scripts/make_mpc_pid_configs.py. The choices are
documented in docs/mpc-pid.md ("Tuning protocol")."""
import json
import os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")

START = {"spiral": (0.5, 0.0, 1.0), "composite": (0.8, 0.0, 2.0), "complex_helical": (0.0, 0.0, 0.0)}

CONNECTIONS = [
    "ref.position -> ctrl.position_ref", "ref.velocity -> ctrl.velocity_ref",
    "ref.acceleration -> ctrl.acceleration_ref", "ref.yaw -> ctrl.yaw_ref",
    "plant.position -> ctrl.position", "plant.attitude -> ctrl.attitude",
    "plant.velocity -> ctrl.velocity", "plant.rates -> ctrl.rates", "ctrl.U -> plant.U"]

# Search ranges (the thesis prints none): docs/mpc-pid.md, "Tuning protocol".
BOUNDS = {
    "Qz1": [0.01, 100], "Qz2": [0.01, 100], "Rz": [0.0001, 1], "Gz1": [0.01, 100], "Gz2": [0.01, 100],
    "Qxy1": [0.01, 100], "Qxy2": [0.01, 100], "Rxy": [0.01, 10], "Gxy1": [0.01, 100], "Gxy2": [0.01, 100],
    "Nc": [1, 10], "Np": [2, 40],
    "Kp_theta": [10, 300], "Ki_theta": [0, 20], "Kd_theta": [1, 40], "N_theta": [5, 150],
    "Kp_psi": [1, 100], "Ki_psi": [0, 10], "Kd_psi": [0.5, 20], "N_psi": [5, 150],
    "Kp_phi": [10, 300], "Ki_phi": [0, 20], "Kd_phi": [1, 40], "N_phi": [5, 150],
    "U1B": [12, 34.7], "U2B": [0.1, 2.08], "U3B": [0.1, 2.08], "U4B": [0.02, 0.35],
}

# Thesis Table 12 for the cooperative PSO; PSO and GA at the same 20,000-flight budget.
TABLE12 = {"swarm_size": 25, "generations": 400, "w": 0.5, "c1": 1.65, "c2": 1.65,
           "vmax_fraction": 0.2, "epsilon": 0.2}
BUDGET = 2 * 25 * 400


def graph(trajectory, controller):
    x0, y0, z0 = START[trajectory]
    return {
        "components": {
            "ref": {"type": trajectory},
            "ctrl": controller,
            "plant": {"type": "quadrotor", "params": {"x0": x0, "y0": y0, "z0": z0}},
        },
        "connections": CONNECTIONS,
        "simulation": {"t_end": 80.0, "dt": 0.01, "integrator": "rk4",
                       "log": ["ref.position", "plant.position", "plant.attitude", "ctrl.U"]},
    }


def tracking():
    return [{"reference": "ref.position", "output": "plant.position"}]


def objective():  # eq. (131): sum over the samples of the Euclidean position error
    return {"metric": "ste", "reference": "ref.position", "output": "plant.position"}


def tunables():
    return {"bounds": {"ctrl." + k: v for k, v in BOUNDS.items()}}


def write(name, cfg):
    path = os.path.join(ROOT, "configs", name + ".json")
    with open(path, "w") as f:
        f.write(json.dumps(cfg, indent=2) + "\n")
    print("wrote", os.path.relpath(path, ROOT))


def main():
    mpc = {"type": "mpc_pid", "params": {"dt": 0.01}}
    for traj in ("spiral", "composite", "complex_helical"):
        cfg = {"name": f"quadrotor_pid_cascade_{traj}_rk4",
               "description": f"The hand-tuned PID cascade (the PID row of thesis Tables 13-15) on the {traj} trajectory, on the same plant, integrator (RK4, 0.01 s) and 80 s as the MPC-PID tuning configs; the baseline those compare tasks fly. See docs/pid-cascade.md.",
               **graph(traj, {"type": "pid_cascade", "params": {"dt": 0.01}}),
               "task": {"kind": "simulate", "tracking": tracking()}}
        write(cfg["name"], cfg)

    cfg = {"name": "quadrotor_mpc_pid_spiral_tune_cpso",
           "description": "One cooperative-PSO tuning of the MPC-PID (thesis 5.2.3) on the 80 s spiral with the Table 12 settings: one swarm per declared group (mpc: 12 weights and horizons, pid: 16 gains and bounds), 25 particles each, w = 0.5, c1 = c2 = 1.65, v_max = 0.2 of each range, 400 generations, epsilon = 0.2: 20,000 flights. Fitness eq. (131).",
           **graph("spiral", mpc),
           "task": {"kind": "tune", "tracking": tracking(), "objective": objective(),
                    "optimizer": {"type": "cpso", "params": TABLE12},
                    "tunables": tunables(), "max_evaluations": BUDGET, "seed": 1, "threads": 2}}
    write(cfg["name"], cfg)

    for traj in ("spiral", "composite"):
        for reduced in (True, False):
            compare(traj, reduced)


def methods(generations):
    """CPSO with Table 12; PSO and GA at the same budget (2 x 25 particles = 50 flights per
    generation). PSO keeps its literature defaults (Clerc's constriction-equivalent w = 0.7298,
    c1 = c2 = 1.49618) with a 50-particle swarm; the GA its MATLAB-like defaults with P = 50 (its
    elites are not re-evaluated, so it runs until the budget, not a generation count)."""
    return [
        {"name": "COOP-PSO", "optimizer": {"type": "cpso", "params": dict(TABLE12, generations=generations)}},
        {"name": "GA", "optimizer": {"type": "ga", "params": {"population_size": 50, "generations": 100000}}},
        {"name": "PSO", "optimizer": {"type": "pso", "params": {"swarm_size": 50, "generations": generations,
                                                                  "vmax_fraction": 0.2}}},
    ]


def compare(trajectory, reduced):
    runs, generations = (20, 40) if reduced else (20, 400)
    budget = 50 * generations
    suffix = "_reduced" if reduced else ""
    table = {"spiral": "13 (and 15: robustness on the complex helical)", "composite": "14"}[trajectory]
    what = (f"Reduced protocol ({runs} runs, {generations} generations = {budget} flights per run), minutes on 2 cores"
            if reduced else f"Full protocol of the thesis ({runs} runs x {budget} flights per method)")
    task = {"kind": "compare", "tracking": tracking(), "objective": objective(),
            "methods": methods(generations), "runs": runs, "reference": "COOP-PSO",
            "max_evaluations": budget, "tunables": tunables(), "seed": 131, "threads": 2,
            "baselines": [{"name": "PID", "config": f"quadrotor_pid_cascade_{trajectory}_rk4.json"}]}
    if trajectory == "spiral":
        task["also_evaluate"] = [{"name": "complex_helical",
                                  "components": {"ref": {"type": "complex_helical"},
                                                 "plant": {"params": {"x0": 0.0, "y0": 0.0, "z0": 0.0}}},
                                  "baselines": [{"name": "PID", "config": "quadrotor_pid_cascade_complex_helical_rk4.json"}]}]
    cfg = {"name": f"compare_mpc_pid_{trajectory}{suffix}",
           "description": f"Thesis Table {table}: the MPC-PID tuned on the 80 s {trajectory} by cooperative PSO (Table 12), GA and PSO at equal budgets, fitness eq. (131), t-tests against COOP-PSO; the hand-tuned PID cascade as the fixed baseline (one-sample t-test). {what}. See docs/mpc-pid.md and docs/results/.",
           **graph(trajectory, {"type": "mpc_pid", "params": {"dt": 0.01}}), "task": task}
    cfg["simulation"]["log"] = []  # the compare task reports metrics; flights are re-run for plots on demand
    write(cfg["name"], cfg)


if __name__ == "__main__":
    main()
