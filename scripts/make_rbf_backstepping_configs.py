#!/usr/bin/env python3
"""Writes the compare configs of thesis Tables 9 and 10 (section 5.1.4): backstepping against
RBF-backstepping, both controllers' twelve gains tuned by PSO at the same budget, controller
sampling 0.1 s, on the spiral (eq. 100) and the complex trajectory (eq. 101). Run from the
repository root: python3 scripts/make_rbf_backstepping_configs.py. The protocol and its choices:
docs/rbf-backstepping.md ("Tables 9 and 10")."""
import json
import os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
MODELS = {f"model_h_{a}": f"models/rbf_backstepping/h_{a}.json"  # relative to the config, in configs/
          for a in ("x", "y", "z", "phi", "theta", "psi")}
# Table 11 physics with Table 7's drag magnitudes (ERRATA Q13), as configs/quadrotor_backstepping_spiral.json.
DRAG = {"Kx": 0.096, "Ky": 0.222, "Kz": 0.092, "Kphi": 0.06, "Ktheta": 0.06, "Kpsi": 0.02}
# At rest at the reference's initial point, so STE measures tracking rather than a start transient
# (the thesis prints no initial state; its STE of 7.5-9.9 m leaves no room for the 1.1 m offset
# of a start at the origin). The complex trajectory starts at the origin.
START = {"spiral": {"x0": 0.5, "y0": 0.0, "z0": 1.0}, "complex": {"x0": 0.0, "y0": 0.0, "z0": 0.0}}
CONNECTIONS = [
    "reference.position -> controller.position_ref", "reference.velocity -> controller.velocity_ref",
    "reference.acceleration -> controller.acceleration_ref", "reference.yaw -> controller.yaw_ref",
    "plant.position -> controller.position", "plant.attitude -> controller.attitude",
    "plant.velocity -> controller.velocity", "plant.rates -> controller.rates", "controller.U -> plant.U"]
BOUNDS = {f"controller.k{i}": [0.1, 10.0] for i in range(1, 13)}


def compare(trajectory, reduced):
    runs, swarm, generations = (20, 20, 20) if reduced else (20, 40, 50)
    budget = swarm * generations
    pso = {"type": "pso", "params": {"swarm_size": swarm, "generations": generations}}
    table = {"spiral": 9, "complex": 10}[trajectory]
    what = (f"Reduced protocol: {runs} runs x {budget} flights per controller" if reduced
            else f"Full protocol: {runs} runs x {budget} flights per controller")
    cfg = {
        "name": f"compare_rbf_backstepping_{trajectory}" + ("_reduced" if reduced else ""),
        "description": f"Thesis Table {table}: backstepping vs RBF-backstepping on the 80 s {trajectory} trajectory, each controller's gains k1..k12 tuned by PSO ({swarm} particles x {generations} generations) at the same budget, controller sampling 0.1 s, objective STE (eq. 103); SAE x, y, z and STE of each run's best. {what}. See docs/rbf-backstepping.md and docs/results/.",
        "components": {
            "reference": {"type": trajectory},
            "controller": {"type": "backstepping", "params": {"dt": 0.1}},
            "plant": {"type": "quadrotor", "params": dict(DRAG, **START[trajectory])},
        },
        "connections": CONNECTIONS,
        "simulation": {"t_end": 80.0, "dt": 0.01, "log": []},
        "task": {
            "kind": "compare",
            "tracking": [{"reference": "reference.position", "output": "plant.position"}],
            "objective": {"metric": "ste", "reference": "reference.position", "output": "plant.position"},
            "methods": [
                {"name": "RBF-backstepping", "optimizer": pso,
                 "components": {"controller": {"type": "rbf_backstepping", "params": dict(MODELS, dt=0.1)}}},
                {"name": "Backstepping", "optimizer": pso},
            ],
            "runs": runs, "reference": "RBF-backstepping", "max_evaluations": budget,
            "tunables": {"bounds": BOUNDS}, "seed": 103, "threads": 2,
        },
    }
    path = os.path.join(ROOT, "configs", cfg["name"] + ".json")
    with open(path, "w") as f:
        f.write(json.dumps(cfg, indent=2) + "\n")
    print("wrote", os.path.relpath(path, ROOT))


for trajectory in ("spiral", "complex"):
    for reduced in (True, False):
        compare(trajectory, reduced)
