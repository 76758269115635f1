"""One rule for relative paths (issue 25 item 4), and one error for a misnamed input (item 9).

A file parameter (table_source.file, declared a file in its descriptor) is taken from the config
file's folder, whatever the working directory; a --set value too; a missing file is an error at
the key naming the absolute path tried (exit 2). Every committed config in configs/ validates from
another working directory, except those whose inputs another run writes (listed below, each
checked to fail only for that input). A connection to an input the block does not have gives that
one error, with "did you mean", and not also "input ... is not connected".
Environment: CICADA_CLI (the cicada binary), CICADA_SOURCE_DIR.
"""
import glob
import json
import os
import subprocess
import tempfile
import unittest

CLI = os.environ["CICADA_CLI"]
SOURCE = os.environ["CICADA_SOURCE_DIR"]

# Configs that read what another run writes (a pre-training run's timeseries.csv, the BSM1 data
# script's generated/ files, the FMU the build makes under build/): the path each fails on.
PRODUCED_ELSEWHERE = ("/runs/", "/data/bsm1/generated/", "/build/tests/fmus/")


def cli(args, cwd):
    return subprocess.run([CLI] + args, cwd=cwd, capture_output=True, text=True)


def table_config(file):
    return {"name": "paths", "components": {
        "ref": {"type": "table_source", "params": {"file": file, "columns": "a"}}},
        "connections": [], "simulation": {"t_end": 2.0, "dt": 0.5, "log": ["ref.y"]},
        "task": {"kind": "simulate"}}


class RelativePaths(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = os.path.realpath(self.tmp.name)
        self.folder = os.path.join(self.root, "experiment")
        self.elsewhere = os.path.join(self.root, "elsewhere")
        os.makedirs(os.path.join(self.folder, "data"))
        os.makedirs(self.elsewhere)
        with open(os.path.join(self.folder, "data", "in.csv"), "w") as f:
            f.write("t,a\n0,1\n1,2\n2,3\n")

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, config):
        path = os.path.join(self.folder, "c.json")
        with open(path, "w") as f:
            json.dump(config, f)
        return path

    def test_a_file_parameter_is_taken_from_the_config_folder_from_anywhere(self):
        config = self.write(table_config("data/in.csv"))
        out = os.path.join(self.root, "out")
        p = cli(["run", config, "--out", out, "--quiet"], cwd=self.elsewhere)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
        with open(os.path.join(out, "config.resolved.json")) as f:
            resolved = json.load(f)
        self.assertEqual(resolved["components"]["ref"]["params"]["file"],
                         os.path.join(self.folder, "data", "in.csv"))
        with open(os.path.join(out, "timeseries.csv")) as f:
            self.assertEqual([l.split(",")[1].strip() for l in f.readlines()[1:]], ["1", "1.5", "2", "2.5", "3"])

    def test_a_missing_file_names_the_key_and_the_absolute_path(self):
        config = self.write(table_config("data/nope.csv"))
        p = cli(["validate", config], cwd=self.elsewhere)
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
        tried = os.path.join(self.folder, "data", "nope.csv")
        self.assertIn("component 'ref' (table_source): parameter 'file': no file " + tried +
                      " (relative to the config's folder)", p.stderr)
        self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)

    def test_a_set_value_is_taken_from_the_config_folder(self):
        config = self.write(table_config("data/nope.csv"))
        p = cli(["validate", config, "--set", "components.ref.params.file=data/in.csv"], cwd=self.elsewhere)
        self.assertEqual(p.returncode, 0, p.stdout + p.stderr)

    def test_a_fit_task_data_error_names_the_absolute_path(self):
        config = self.write({"name": "f", "task": {"kind": "fit", "data": "data/none.csv"}})
        p = cli(["validate", config], cwd=self.elsewhere)
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
        self.assertIn("task.data: no file " + os.path.join(self.folder, "data", "none.csv"), p.stderr)

    def test_every_committed_config_validates_from_another_folder(self):
        produced = []
        for config in sorted(glob.glob(os.path.join(SOURCE, "configs", "*.json"))):
            p = cli(["validate", config], cwd=self.elsewhere)
            if p.returncode == 0:
                continue
            tried = [m for m in PRODUCED_ELSEWHERE if m in os.path.normpath(p.stderr)]
            self.assertTrue(tried, os.path.basename(config) + ": " + p.stderr)
            self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
            produced.append(os.path.basename(config))
        self.assertLess(len(produced), 25, produced)


class MisnamedInput(unittest.TestCase):
    def test_one_error_for_a_connection_to_an_input_the_block_lacks(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "c.json")
            with open(path, "w") as f:
                json.dump({"name": "bad_port", "components": {
                    "ref": {"type": "step", "params": {"final": 1.0}},
                    "pid": {"type": "pid", "params": {"dt": 0.1}},
                    "plant": {"type": "lag1"}},
                    "connections": ["ref.r -> pid.rr", "plant.y -> pid.y", "pid.u -> plant.u"],
                    "simulation": {"t_end": 1.0, "dt": 0.1}, "task": {"kind": "simulate"}}, f)
            p = cli(["validate", path], cwd=d)
        self.assertEqual(p.returncode, 2, p.stdout + p.stderr)
        lines = p.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, p.stderr)
        self.assertIn("component 'pid' (pid) has no input 'rr' (did you mean 'r'?)", lines[0])
        self.assertNotIn("is not connected", p.stderr)


if __name__ == "__main__":
    unittest.main()
