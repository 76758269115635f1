"""Provenance in every result (issue 25 item 2), through the CLI.

metrics.json and config.resolved.json carry the cicada version, the build commit and the compiler,
and each plugin library the run used with its components and SHA-256; comparison.md ends with the
same. Each SHA-256 is checked against Python's hashlib reading the library itself.
Environment: CICADA_CLI (the cicada binary), CICADA_SOURCE_DIR.
"""
import hashlib
import json
import os
import re
import subprocess
import tempfile
import unittest

CLI = os.environ["CICADA_CLI"]
SOURCE = os.environ["CICADA_SOURCE_DIR"]


def sha256_of(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def run(args, cwd=None):
    p = subprocess.run([CLI] + args, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        raise AssertionError(f"cicada {' '.join(args)} exited {p.returncode}: {p.stdout}{p.stderr}")
    return p


def load(path):
    with open(path) as f:
        return json.load(f)


class Provenance(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def check_build(self, p):
        self.assertRegex(p["cicada_version"], r"^\d+\.\d+\.\d+$")
        # git describe --always --dirty: a tag-count-g<hash> or a bare hash, maybe -dirty; "unknown" outside git.
        self.assertRegex(p["build_commit"], r"^(unknown|[\w.\-]*[0-9a-f]{7,}(-dirty)?)$")
        self.assertTrue(p["compiler"]["id"])
        self.assertTrue(p["compiler"]["version"])

    def test_tune_records_build_and_each_used_library_with_its_sha256(self):
        out = os.path.join(self.dir, "q")
        run(["run", os.path.join(SOURCE, "configs/quickstart_narx_pid_pso.json"), "--out", out, "--quiet"])
        m = load(os.path.join(out, "metrics.json"))
        p = m["provenance"]
        self.check_build(p)
        components = sorted(c["name"] for lib in p["plugins"] for c in lib["components"])
        self.assertEqual(components, ["narx", "pid", "pso", "sine"])  # what the run used, not every library
        for lib in p["plugins"]:
            self.assertTrue(os.path.isabs(lib["library"]), lib)
            self.assertEqual(lib["sha256"], sha256_of(lib["library"]), lib["library"])
            self.assertRegex(lib["abi"], r"^\d+\.\d+$")
            self.assertTrue(lib["plugin"])
            for c in lib["components"]:
                self.assertIn("version", c)
        resolved = load(os.path.join(out, "config.resolved.json"))
        self.assertEqual(resolved["provenance"], p)

    def test_comparison_md_ends_with_the_provenance(self):
        cfg = {
            "components": {"f": {"type": "sphere", "params": {"dim": 2}}},
            "simulation": {"t_end": 1.0, "dt": 1.0},
            "task": {"kind": "compare", "runs": 2, "max_evaluations": 40, "objective": {"signal": "f.f"},
                     "methods": [{"name": "PSO", "optimizer": {"type": "pso", "params": {"swarm_size": 10, "generations": 4}}},
                                 {"name": "GA", "optimizer": {"type": "ga", "params": {"population_size": 10, "generations": 10}}}]},
        }
        path = os.path.join(self.dir, "cmp.json")
        with open(path, "w") as f:
            json.dump(cfg, f)
        out = os.path.join(self.dir, "c")
        run(["run", path, "--out", out, "--quiet"])
        p = load(os.path.join(out, "metrics.json"))["provenance"]
        with open(os.path.join(out, "comparison.md")) as f:
            md = f.read()
        foot = md[md.index("Provenance: "):]
        self.assertIn(f"cicada {p['cicada_version']}, build {p['build_commit']}, compiler {p['compiler']['id']}", foot)
        listed = re.findall(r"^- `([^`]+)` \(plugin [^;]+; ([^)]*)\): SHA-256 ([0-9a-f]{64})$", foot, re.M)
        self.assertEqual(sorted(n for _, names, _ in listed for n in names.split(", ")),
                         sorted(f"{c['name']} {c['version']}" for lib in p["plugins"] for c in lib["components"]))
        for library, _, sha in listed:
            self.assertEqual(sha, sha256_of(library), library)


if __name__ == "__main__":
    unittest.main()
