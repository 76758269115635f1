"""tuned.json (issue 25 item 3), through the CLI.

A tune writes tuned.json: the experiment with the best parameters in the components and a simulate
task with the tuning objective. `cicada run tuned.json`, from another working directory, reports a
fitness equal to the tune's best fitness exactly (bit for bit: JSON doubles round trip). A file the
tuned experiment reads (a table_source CSV named relative to where the tune ran) becomes absolute.
A compare writes tuned-<method>.json from each method's best run, on the method's own graph.
Environment: CICADA_CLI (the cicada binary), CICADA_SOURCE_DIR.
"""
import json
import os
import subprocess
import tempfile
import unittest

CLI = os.environ["CICADA_CLI"]
SOURCE = os.environ["CICADA_SOURCE_DIR"]


def run(args, cwd=None):
    p = subprocess.run([CLI] + args, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        raise AssertionError(f"cicada {' '.join(args)} exited {p.returncode}: {p.stdout}{p.stderr}")
    return p


def load(path):
    with open(path) as f:
        return json.load(f)


class TunedConfig(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.elsewhere = os.path.join(self.dir, "elsewhere")
        os.mkdir(self.elsewhere)

    def tearDown(self):
        self.tmp.cleanup()

    def test_quickstart_tuned_json_flies_the_best_candidate(self):
        out = os.path.join(self.dir, "q")
        run(["run", os.path.join(SOURCE, "configs/quickstart_narx_pid_pso.json"), "--out", out, "--quiet"])
        m = load(os.path.join(out, "metrics.json"))
        self.assertEqual(m["tuned_config"], "tuned.json")
        tuned = load(os.path.join(out, "tuned.json"))
        self.assertEqual(tuned["task"]["kind"], "simulate")
        self.assertEqual(tuned["task"]["objective"], m["objective"])
        for name, value in m["best_parameters_flat"].items():
            block, param = name.split(".", 1)
            self.assertEqual(tuned["components"][block]["params"][param], value, name)
        again = os.path.join(self.dir, "again")
        run(["run", os.path.join(out, "tuned.json"), "--out", again, "--quiet"], cwd=self.elsewhere)
        flown = load(os.path.join(again, "metrics.json"))
        self.assertEqual(flown["task"], "simulate")
        self.assertEqual(flown["fitness"], m["best_fitness"])  # exactly
        self.assertEqual(flown["tracking"][0]["sae"], m["tracking"][0]["sae"])

    def test_start_point_and_bounds_are_recorded(self):
        source = load(os.path.join(SOURCE, "configs/quickstart_narx_pid_pso.json"))
        out = os.path.join(self.dir, "q")
        p = run(["run", os.path.join(SOURCE, "configs/quickstart_narx_pid_pso.json"), "--out", out, "--quiet"])
        m = load(os.path.join(out, "metrics.json"))
        # The quick start's best kd is 2.0, its upper bound; the others lie inside.
        self.assertEqual(m["at_bound"], [{"name": "controller.kd", "value": 2.0, "bound": "upper", "limit": 2.0}])
        self.assertIn("within 0.1 % of a bound: controller.kd (upper)", p.stderr)
        pid = source["components"]["controller"]["params"]
        self.assertEqual(m["start_parameters"], {f"controller.{k}": pid[k] for k in ("kp", "ki", "kd", "n")})
        # The start point's fitness: the config as written, flown as a simulate with the objective.
        source["task"] = {"kind": "simulate", "objective": source["task"]["objective"]}
        path = os.path.join(self.dir, "start.json")
        with open(path, "w") as f:
            json.dump(source, f)
        start = os.path.join(self.dir, "start")
        run(["run", path, "--out", start, "--quiet"])
        self.assertEqual(m["start_fitness"], load(os.path.join(start, "metrics.json"))["fitness"])
        self.assertGreater(m["start_fitness"], m["best_fitness"])

    def test_a_file_named_relative_to_the_tune_resolves_from_anywhere(self):
        work = os.path.join(self.dir, "work")
        os.mkdir(work)
        with open(os.path.join(work, "ref.csv"), "w") as f:
            f.write("t,r\n0,0\n5,1\n10,1\n15,0.5\n20,0.5\n")
        cfg = {
            "components": {
                "reference": {"type": "table_source", "params": {"file": "ref.csv", "columns": "r"}},
                "controller": {"type": "pid", "params": {"kp": 1.0, "ki": 0.1, "dt": 0.1}},
                "plant": {"type": "lag1", "params": {"tau": 2.0}},
            },
            "connections": ["reference.y -> controller.r", "plant.y -> controller.y", "controller.u -> plant.u"],
            "simulation": {"t_end": 20.0, "dt": 0.1, "log": ["reference.y", "plant.y"]},
            "task": {"kind": "tune", "objective": {"metric": "sae", "reference": "reference.y", "output": "plant.y"},
                     "optimizer": {"type": "pso", "params": {"swarm_size": 8, "generations": 5}},
                     "tunables": {"only": ["controller.kp", "controller.ki"],
                                  "bounds": {"controller.kp": [0.1, 5.0], "controller.ki": [0.0, 2.0]}},
                     "max_evaluations": 40, "seed": 3},
        }
        with open(os.path.join(work, "tune.json"), "w") as f:
            json.dump(cfg, f)
        run(["run", "tune.json", "--out", "out", "--quiet"], cwd=work)
        out = os.path.join(work, "out")
        tuned = load(os.path.join(out, "tuned.json"))
        self.assertEqual(tuned["components"]["reference"]["params"]["file"], os.path.join(work, "ref.csv"))
        again = os.path.join(self.dir, "again")
        run(["run", os.path.join(out, "tuned.json"), "--out", again, "--quiet"], cwd=self.elsewhere)
        self.assertEqual(load(os.path.join(again, "metrics.json"))["fitness"],
                         load(os.path.join(out, "metrics.json"))["best_fitness"])

    def test_compare_writes_each_methods_best_run(self):
        cfg = {
            "components": {"f": {"type": "sphere", "params": {"dim": 3}}},
            "simulation": {"t_end": 1.0, "dt": 1.0},
            "task": {"kind": "compare", "runs": 3, "max_evaluations": 60, "objective": {"signal": "f.f"},
                     "methods": [{"name": "PSO", "optimizer": {"type": "pso", "params": {"swarm_size": 10, "generations": 6}}},
                                 {"name": "G A", "optimizer": {"type": "ga", "params": {"population_size": 10, "generations": 10}},
                                  "components": {"f": {"params": {"dim": 4}}}}]},  # its own graph
        }
        path = os.path.join(self.dir, "cmp.json")
        with open(path, "w") as f:
            json.dump(cfg, f)
        out = os.path.join(self.dir, "c")
        run(["run", path, "--out", out, "--quiet"])
        m = load(os.path.join(out, "metrics.json"))
        for method, file in zip(m["methods"], ["tuned-pso.json", "tuned-g_a.json"]):
            self.assertEqual(method["tuned_config"], file)
            again = os.path.join(self.dir, "again-" + file)
            run(["run", os.path.join(out, file), "--out", again, "--quiet"], cwd=self.elsewhere)
            self.assertEqual(len(load(os.path.join(out, file))["components"]["f"]["params"]["x"]),
                             4 if file == "tuned-g_a.json" else 3)
            best = min(r["best_fitness"] for r in method["runs"])
            self.assertEqual(load(os.path.join(again, "metrics.json"))["fitness"], best, file)


if __name__ == "__main__":
    unittest.main()
