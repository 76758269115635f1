"""The reverse-acting pid on the CSTR's cA (issue 25 item 6), through the CLI.

configs/cstr_ca_pid_pso.json tunes a pid with direction "reverse" on cA through Tj (raising Tj
lowers cA) by PSO on 100 evaluations. The tuned loop tracks the step to cA = 0.2 mol/l (final
error below 0.005 mol/l); the same gains with direction "direct" do not (cA ends far from the set
point, Tj at its upper limit); and a direct pid whose direction is not given is the same run as
one that says "direct" (the default is today's behaviour, bit for bit).
Environment: CICADA_CLI (the cicada binary), CICADA_SOURCE_DIR.
"""
import csv
import json
import os
import subprocess
import tempfile
import unittest

CLI = os.environ["CICADA_CLI"]
SOURCE = os.environ["CICADA_SOURCE_DIR"]
CONFIG = os.path.join(SOURCE, "configs", "cstr_ca_pid_pso.json")


def run(args):
    p = subprocess.run([CLI] + args, capture_output=True, text=True)
    if p.returncode != 0:
        raise AssertionError(f"cicada {' '.join(args)} exited {p.returncode}: {p.stdout}{p.stderr}")


def last_row(out):
    with open(os.path.join(out, "timeseries.csv")) as f:
        rows = list(csv.reader(f))
    head = [h.split(" [")[0] for h in rows[0]]
    return dict(zip(head, map(float, rows[-1])))


class CstrCaPid(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.tune = os.path.join(cls.tmp.name, "tune")
        run(["run", CONFIG, "--out", cls.tune, "--quiet"])
        cls.tuned = os.path.join(cls.tune, "tuned.json")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def fly(self, name, *sets):
        out = os.path.join(self.tmp.name, name)
        args = ["run", self.tuned, "--out", out, "--quiet"]
        for s in sets:
            args += ["--set", s]
        run(args)
        return out

    def test_the_tuned_reverse_loop_tracks(self):
        end = last_row(self.fly("reverse"))
        self.assertEqual(end["setpoint.r"], 0.2)
        self.assertLess(abs(end["plant.cA"] - 0.2), 0.005, end)

    def test_the_same_gains_acting_direct_do_not_track(self):
        end = last_row(self.fly("direct", "components.controller.params.direction=direct"))
        self.assertGreater(abs(end["plant.cA"] - 0.2), 0.1, end)
        self.assertEqual(end["controller.u"], 350.0)

    def test_direct_is_the_default(self):
        with open(self.tuned) as f:
            tuned = json.load(f)
        tuned["components"]["controller"]["params"].pop("direction")
        tuned["components"]["controller"]["params"]["kp"] = 5.0  # stays within the limits
        given = os.path.join(self.tmp.name, "default.json")
        with open(given, "w") as f:
            json.dump(tuned, f)
        run(["run", given, "--out", os.path.join(self.tmp.name, "d1"), "--quiet"])
        run(["run", given, "--out", os.path.join(self.tmp.name, "d2"), "--quiet",
             "--set", "components.controller.params.direction=direct"])
        with open(os.path.join(self.tmp.name, "d1", "timeseries.csv")) as a, \
                open(os.path.join(self.tmp.name, "d2", "timeseries.csv")) as b:
            self.assertEqual(a.read(), b.read())


if __name__ == "__main__":
    unittest.main()
