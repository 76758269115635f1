"""The Python module against the CLI: the same results, the same messages (docs/python.md).

Run by ctest (tests/CMakeLists.txt) with PYTHONPATH at the built module, CICADA_CLI the cicada
binary and CICADA_SOURCE_DIR the checkout.
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import cicada

SOURCE = os.environ["CICADA_SOURCE_DIR"]
CLI = os.environ["CICADA_CLI"]
QUICKSTART = os.path.join(SOURCE, "configs", "quickstart_narx_pid_pso.json")
# A small budget: two PSO generations of the quick start's swarm of 30.
BUDGET = {"task.max_evaluations": 60}


def cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True)


def read_csv(path):
    """{signal: column}, the unit dropped from each header ("plant.y []" -> "plant.y")."""
    with open(path) as f:
        header = [h.rsplit(" [", 1)[0] for h in f.readline().strip().split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


class Run(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        # The temporary run folder goes under TMPDIR: a fresh one shows that it is removed.
        cls.tmp = tempfile.TemporaryDirectory()
        cls.scratch = os.path.join(cls.tmp.name, "scratch")
        os.mkdir(cls.scratch)
        os.environ["TMPDIR"] = cls.scratch
        try:
            cls.r = cicada.run(QUICKSTART, set=BUDGET, threads=2)
        finally:
            del os.environ["TMPDIR"]
        cls.cli_out = os.path.join(cls.tmp.name, "cli")
        p = cli("run", QUICKSTART, "--set", "task.max_evaluations=60", "--threads", "2", "--quiet", "--out", cls.cli_out)
        assert p.returncode == 0, p.stderr
        with open(os.path.join(cls.cli_out, "metrics.json")) as f:
            cls.cli_metrics = json.load(f)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_metrics_are_the_clis(self):
        self.assertEqual(self.r["best_fitness"], self.cli_metrics["best_fitness"])
        self.assertEqual(self.r["evaluations"], 60)
        self.assertEqual(self.r["best_parameters"], self.cli_metrics["best_parameters"])

    def test_time_series_are_numpy_arrays_of_the_clis_table(self):
        ts = self.r["timeseries"]
        expected = read_csv(os.path.join(self.cli_out, "timeseries.csv"))
        self.assertEqual(list(ts), list(expected))
        for name in ("t", "reference.r", "plant.y", "controller.u"):
            self.assertIn(name, ts)
        self.assertEqual(len(ts["t"]), 401)  # t = 0 .. 400 s, dt = 1 s
        for name, column in ts.items():
            self.assertIsInstance(column, np.ndarray)
            self.assertEqual(column.dtype, np.float64)
            np.testing.assert_allclose(column, expected[name], rtol=1e-12, err_msg=name)

    def test_history_is_the_best_so_far_per_batch(self):
        h = self.r["history"]
        np.testing.assert_array_equal(h["evaluations"], [30, 60])  # two batches of the swarm of 30
        self.assertEqual(h["best_fitness"][-1], self.r["best_fitness"])
        self.assertEqual(self.r["units"]["t"], "s")

    def test_temporary_folder_is_removed(self):
        self.assertEqual(os.listdir(self.scratch), [])

    def test_out_keeps_the_folder(self):
        out = os.path.join(self.tmp.name, "kept")
        r = cicada.run(QUICKSTART, set={"task.max_evaluations": 30}, threads=1, out=out)
        with open(os.path.join(out, "metrics.json")) as f:
            self.assertEqual(json.load(f)["best_fitness"], r["best_fitness"])
        self.assertTrue(os.path.exists(os.path.join(out, "timeseries.csv")))

    def test_set_values_keep_their_type(self):
        # A str is written as a JSON string: "30" is not the number 30.
        with self.assertRaises(cicada.ConfigError):
            cicada.run(QUICKSTART, set={"task.max_evaluations": "30"})
        with self.assertRaises(TypeError):
            cicada.run(QUICKSTART, set="task.max_evaluations=30")

    def test_set_takes_numpy_values(self):
        r = cicada.run(QUICKSTART, set={"task.max_evaluations": np.int64(30)})
        self.assertEqual(r["evaluations"], 30)
        with self.assertRaisesRegex(TypeError, "set: a value of type object has no JSON form"):
            cicada.run(QUICKSTART, set={"task.max_evaluations": object()})


class IssueCommand(unittest.TestCase):
    def test_the_full_quick_start_prints_the_clis_number(self):
        # Verbatim the issue's check: python3 -c "import cicada; print(cicada.run(...)['best_fitness'])"
        code = "import cicada; print(cicada.run('configs/quickstart_narx_pid_pso.json')['best_fitness'])"
        p = subprocess.run([sys.executable, "-c", code], cwd=SOURCE, capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        with tempfile.TemporaryDirectory() as tmp:
            q = cli("run", QUICKSTART, "--quiet", "--out", os.path.join(tmp, "out"))
            self.assertEqual(q.returncode, 0, q.stderr)
            with open(os.path.join(tmp, "out", "metrics.json")) as f:
                self.assertEqual(p.stdout.strip(), str(json.load(f)["best_fitness"]))


class Errors(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, name, text):
        path = os.path.join(self.tmp.name, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_bad_config_raises_the_clis_message_with_its_position(self):
        with open(QUICKSTART) as f:
            text = f.read().replace('"type": "pid"', '"type": "pdi"')
        bad = self.write("bad.json", text)
        line = next(i for i, l in enumerate(text.splitlines(), 1) if '"pdi"' in l)
        with self.assertRaises(cicada.ConfigError) as caught:
            cicada.run(bad)
        message = str(caught.exception)
        self.assertIn(f"bad.json:{line}:", message)
        self.assertIn("unknown component type 'pdi' (did you mean 'pid'?)", message)
        p = cli("run", bad, "--quiet", "--out", os.path.join(self.tmp.name, "out"))
        self.assertEqual(p.returncode, 2)
        self.assertEqual(message, p.stderr.strip())
        d = caught.exception.diagnostics[0]
        self.assertEqual((d["file"], d["line"]), (bad, line))
        self.assertIsInstance(caught.exception, cicada.Error)
        self.assertIsInstance(caught.exception, ValueError)

    def test_json_syntax_error_names_line_and_column(self):
        bad = self.write("syntax.json", '{\n  "name": "x",\n  "components": {,}\n}\n')
        with self.assertRaises(cicada.ConfigError) as caught:
            cicada.run(bad)
        p = cli("validate", bad)
        self.assertEqual(str(caught.exception), p.stderr.strip())
        self.assertRegex(str(caught.exception), r"syntax\.json:3:\d+: ")

    def test_missing_file(self):
        with self.assertRaises(cicada.ConfigError):
            cicada.run(os.path.join(self.tmp.name, "absent.json"))

    def test_negative_seed(self):
        with self.assertRaises(ValueError):
            cicada.run(QUICKSTART, seed=-1)

    def test_integers_read_as_the_cli_reads_them(self):
        # Issue 22, class 7: any Python int reaches the same check as --seed / --threads, with the
        # CLI's words after the option's name (pybind11 refused 2**64 with a TypeError of its own).
        cases = [
            ("seed", 2**64, "seed = 18446744073709551616 is out of range: it must be from 0 to 18446744073709551615"),
            ("seed", 10**30, "seed = 1000000000000000000000000000000 is out of range"),
            ("seed", -1, "seed = -1 is out of range"),
            ("seed", 1.5, "seed must be a whole number from 0 to 18446744073709551615, got 1.5"),
            ("threads", 2.5, "threads must be a whole number from 0 to 1048576 (0 = every core), got 2.5"),
            ("threads", 2**40, "threads = 1099511627776 is out of range"),
        ]
        for key, value, says in cases:
            with self.subTest(key=key, value=value):
                with self.assertRaises(ValueError) as caught:
                    cicada.run(QUICKSTART, **{key: value})
                self.assertIn(says, str(caught.exception))
                option = cli("run", QUICKSTART, "--" + key, str(value), "--quiet", "--out", os.path.join(self.tmp.name, "o"))
                self.assertEqual(option.returncode, 2)
                self.assertIn("--" + says, option.stderr)
        with self.assertRaises(TypeError):
            cicada.run(QUICKSTART, seed=True)

    def test_unusable_tmpdir_is_a_run_error(self):
        not_a_folder = self.write("file", "")
        os.environ["TMPDIR"] = not_a_folder
        try:
            with self.assertRaisesRegex(cicada.RunError, "cannot create a temporary results folder"):
                cicada.run(QUICKSTART, set=BUDGET)
        finally:
            del os.environ["TMPDIR"]

    def test_resume_needs_out(self):
        with self.assertRaisesRegex(ValueError, "resume: needs out"):
            cicada.run(QUICKSTART, resume=True)


class SharedOut(unittest.TestCase):
    """Runs into one out= (docs/experiments.md, "Results"): a run owns its target through a lock."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.out = os.path.join(self.tmp.name, "out")

    def tearDown(self):
        self.tmp.cleanup()

    def test_a_target_locked_by_another_process_is_refused_naming_its_pid(self):
        import fcntl
        holder = subprocess.Popen([sys.executable, "-c", (
            "import fcntl, os, sys\n"
            f"f = open({os.path.join(self.tmp.name, '.out.lock')!r}, 'w')\n"
            "fcntl.flock(f, fcntl.LOCK_EX)\n"
            "f.write(str(os.getpid()) + '\\n'); f.flush()\n"
            "print('held', flush=True)\n"
            "sys.stdin.read()\n")], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        try:
            self.assertEqual(holder.stdout.readline().strip(), "held")
            with self.assertRaises(cicada.ConfigError) as caught:
                cicada.run(QUICKSTART, set=BUDGET, out=self.out)
            self.assertIn(f"another run (pid {holder.pid}) is writing there now", str(caught.exception))
            self.assertFalse(os.path.exists(self.out))
        finally:
            holder.stdin.close()
            holder.wait()
            holder.stdout.close()

    def test_threads_with_one_out_never_mix_their_results(self):
        import threading
        results, errors = {}, {}

        def run(seed):
            try:
                results[seed] = cicada.run(QUICKSTART, set=BUDGET, seed=seed, out=self.out, threads=1)
            except cicada.ConfigError as e:
                errors[seed] = str(e)

        threads = [threading.Thread(target=run, args=(seed,)) for seed in (1, 2, 3, 4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(len(results) + len(errors), 4)
        self.assertTrue(results)
        if not errors:  # they may have run one after another: then nothing overlapped, and nothing to refuse
            print(f"note: the 4 runs did not overlap", file=sys.stderr)
        for message in errors.values():
            self.assertIn(f"another run in this process (pid {os.getpid()}) is writing there now", message)
        # The folder is one run's whole: its metrics, config and history agree with that run's.
        with open(os.path.join(self.out, "metrics.json")) as f:
            metrics = json.load(f)
        with open(os.path.join(self.out, "config.resolved.json")) as f:
            seed = json.load(f)["task"]["seed"]
        self.assertIn(seed, results)
        self.assertEqual(metrics["best_fitness"], results[seed]["best_fitness"])
        history = read_csv(os.path.join(self.out, "history.csv"))
        np.testing.assert_array_equal(history["best_fitness"], results[seed]["history"]["best_fitness"])
        self.assertEqual([n for n in os.listdir(self.tmp.name) if n != "out"], [])  # no staging, no lock left


class Plugins(unittest.TestCase):
    def test_plugins_are_the_clis_list(self):
        listed = cicada.plugins()
        p = cli("plugins", "--json")
        self.assertEqual(p.returncode, 0)
        self.assertEqual(listed, json.loads(p.stdout))
        names = {c["name"]: c["kind"] for c in listed}
        self.assertEqual(names.get("pso"), "optimizer")
        self.assertEqual(names.get("narx"), "plant")

    def test_a_broken_library_is_skipped_naming_it(self):
        # A table that announces a block but gives no list (it crashed plugins() before).
        broken = os.path.join(os.environ["CICADA_TEST_PLUGIN_DIR"], "broken", "cicada_test_bad_descriptor_1.so")
        env = dict(os.environ, CICADA_PLUGIN_PATH=broken)
        code = "import cicada; names = [c['name'] for c in cicada.plugins()]; print('pso' in names)"
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(p.stdout.strip(), "True")
        self.assertIn("warning: skipping " + broken, p.stderr)
        self.assertIn("the block list is NULL", p.stderr)

    def test_isolate_turns_a_crashing_plugin_into_failed_candidates(self):
        # Issue 22, class 5, from Python: isolate=True is --isolate. In a child interpreter, since
        # without isolation the segfault ends the process that runs it.
        config = {"components": {"f": {"type": "test_crash", "params": {"mode": "segfault", "above": 0.3}}},
                  "simulation": {"t_end": 1, "dt": 0.5},
                  "task": {"kind": "tune", "objective": {"signal": "f.y"}, "seed": 3,
                           "optimizer": {"type": "pso", "params": {"swarm_size": 8, "generations": 3}},
                           "tunables": {"bounds": {"f.level": [-1, 1]}}}}
        tmp = tempfile.TemporaryDirectory()
        self.addCleanup(tmp.cleanup)
        path = os.path.join(tmp.name, "crash_tune.json")
        with open(path, "w") as f:
            json.dump(config, f)
        env = dict(os.environ, CICADA_PLUGIN_PATH=os.environ["CICADA_TEST_PLUGIN_DIR"])
        code = ("import cicada, json, sys; m = cicada.run(sys.argv[1], threads=2, isolate=%s); "
                "print(json.dumps({k: m.get(k) for k in ('evaluations', 'failed', 'failed_candidates', 'best_parameters_flat')}))")
        p = subprocess.run([sys.executable, "-c", code % "True", path], capture_output=True, text=True, env=env)
        self.assertEqual(p.returncode, 0, p.stderr)
        m = json.loads(p.stdout)
        self.assertEqual(m["evaluations"], 24)
        self.assertGreater(m["failed"], 0)
        self.assertEqual(len(m["failed_candidates"]), m["failed"])
        for c in m["failed_candidates"]:
            self.assertEqual(c["reason"], "the worker was killed by signal 11 (SIGSEGV)")
            self.assertGreater(c["parameters"]["f.level"], 0.3)
        self.assertLessEqual(m["best_parameters_flat"]["f.level"], 0.3)
        # The CLI's --isolate gives the same record.
        out = os.path.join(tmp.name, "crash_cli")
        c = subprocess.run([CLI, "run", path, "--isolate", "--threads", "2", "--quiet", "--out", out],
                           capture_output=True, text=True, env=env)
        self.assertEqual(c.returncode, 0, c.stderr)
        with open(os.path.join(out, "metrics.json")) as f:
            self.assertEqual(json.load(f)["failed_candidates"], m["failed_candidates"])
        # Without it, the crash takes the interpreter with it.
        p = subprocess.run([sys.executable, "-c", code % "False", path], capture_output=True, text=True, env=env)
        self.assertEqual(p.returncode, -11, p.stderr)

    def test_describe(self):
        d = cicada.describe("pid")
        p = cli("describe", "pid")
        self.assertEqual(d, json.loads(p.stdout))
        self.assertEqual(d["name"], "pid")
        self.assertIn("kp", [q["name"] for q in d["parameters"]])

    def test_describe_unknown_name(self):
        with self.assertRaises(cicada.ConfigError) as caught:
            cicada.describe("pdi")
        p = cli("describe", "pdi")
        self.assertEqual(str(caught.exception), p.stderr.strip())
        self.assertIn("did you mean 'pid'?", str(caught.exception))


# The shaped test plant (tests/plugins/shaped, ABI 1.5): its ports and parameters come from a file.
SHAPED = os.path.join(os.environ["CICADA_TEST_PLUGIN_DIR"], "shaped")
TANK = {"inputs": [{"name": "u", "unit": "K"}], "outputs": [{"name": "y", "depends_on": []}], "states": 1,
        "parameters": [{"name": "k", "default": 2, "lo": 0, "hi": 5, "unit": "1/s"}]}


class ShapedComponent(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.shape = os.path.join(self.tmp.name, "tank.shape")
        with open(self.shape, "w") as f:
            json.dump(TANK, f)

    def tearDown(self):
        self.tmp.cleanup()

    def test_describe_a_file_as_the_cli_does(self):
        env = dict(os.environ, CICADA_PLUGIN_PATH=SHAPED)
        code = "import cicada, json, sys; print(json.dumps(cicada.describe(sys.argv[1])))"
        p = subprocess.run([sys.executable, "-c", code, self.shape], capture_output=True, text=True, env=env)
        self.assertEqual(p.returncode, 0, p.stderr)
        c = subprocess.run([CLI, "describe", self.shape], capture_output=True, text=True, env=env)
        self.assertEqual(c.returncode, 0, c.stderr)
        self.assertEqual(json.loads(p.stdout), json.loads(c.stdout))
        self.assertEqual(json.loads(p.stdout)["inputs"][0]["name"], "u")

    def test_run_flies_the_files_shape(self):
        config = os.path.join(self.tmp.name, "config.json")
        with open(config, "w") as f:
            json.dump({"plugin_paths": [SHAPED],
                       "components": {"s": {"type": "step", "params": {"initial": 1, "t_step": 0}},
                                      "plant": {"type": "shaped", "params": {"file": "tank.shape", "k": 1}}},
                       "connections": ["s.r -> plant.u"],
                       "simulation": {"t_end": 2, "dt": 0.1, "integrator": "rk4"}}, f)
        r = cicada.run(config)
        y = r["timeseries"]["plant.y"]
        self.assertAlmostEqual(y[-1], 1 - np.exp(-2.0), places=5)


class ConfigDict(unittest.TestCase):
    """cicada.run(dict): the dict is the config; relative paths in it are read from the working directory."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.cwd = os.getcwd()

    def tearDown(self):
        os.chdir(self.cwd)
        self.tmp.cleanup()

    def test_a_dict_runs_as_its_file_does(self):
        with open(QUICKSTART) as f:
            config = json.load(f)
        by_path = cicada.run(QUICKSTART, set=BUDGET)
        by_dict = cicada.run(config, set=BUDGET)
        self.assertEqual(by_dict["best_fitness"], by_path["best_fitness"])
        self.assertEqual(by_dict["best_parameters"], by_path["best_parameters"])
        self.assertEqual(config["task"]["max_evaluations"], 1800)  # the caller's dict is not changed

    def test_relative_paths_are_read_from_the_working_directory(self):
        data = os.path.join(self.tmp.name, "data.csv")
        x = np.linspace(0, 1, 200)
        np.savetxt(data, np.column_stack([x, np.sin(3 * x)]), delimiter=",", header="x1,y", comments="")
        config = {"name": "fit_dict", "task": {"kind": "fit", "data": "data.csv", "inputs": ["x1"],
                                               "outputs": ["y"], "s_range": [4, 8]}}
        os.chdir(self.tmp.name)
        self.assertEqual(cicada.run(config)["samples"], 200)
        os.mkdir("elsewhere")
        os.chdir("elsewhere")
        with self.assertRaises(cicada.ConfigError) as caught:
            cicada.run(config)
        self.assertIn("data.csv", str(caught.exception))

    def test_a_bad_dict_is_a_config_error_naming_it(self):
        with open(QUICKSTART) as f:
            config = json.load(f)
        config["components"]["controller"]["type"] = "pdi"
        with self.assertRaises(cicada.ConfigError) as caught:
            cicada.run(config)
        self.assertRegex(str(caught.exception), r"^<dict>:\d+:\d+: .*unknown component type 'pdi' \(did you mean 'pid'\?\)")
        with self.assertRaises(TypeError) as caught:
            cicada.run({"name": object()})
        self.assertIn("config: a value of type object has no JSON form", str(caught.exception))


# A child that runs a tune far too long to finish and says "running" at the first progress report
# (2 s in), so that the parent's SIGINT lands while the tune is busy; then a short run in the same
# process, which must be unaffected by the stop.
INTERRUPTED_CHILD = r"""
import signal, sys, cicada
signal.signal(signal.SIGINT, signal.default_int_handler)  # as an interactive session (ctest may start us ignoring it)
config, out = sys.argv[1], sys.argv[2]
said = []
def progress(done, budget, best):
    if not said:
        said.append(1)
        print("running", flush=True)
try:
    cicada.run(config, out=out, progress=progress,
               set={"task.max_evaluations": 10**9, "task.optimizer.params.generations": 10**8})
    print("finished", flush=True)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
r = cicada.run(config, set={"task.max_evaluations": 60})
print("then", r["evaluations"], flush=True)
"""

# A cooperative PSO on a grouped function: the swarm histories of a tune.
CPSO_TUNE = {
    "name": "cpso_swarms",
    "components": {"f": {"type": "grouped_function", "params": {"dim": 10, "group_size": 5, "base": "elliptic", "seed": 3}}},
    "simulation": {"t_end": 1.0, "dt": 1.0, "log": ["f.f"]},
    "task": {"kind": "tune", "objective": {"signal": "f.f"},
             "optimizer": {"type": "cpso", "params": {"swarm_size": 5, "generations": 6}},
             "max_evaluations": 60, "seed": 2},
}
COMPARE = os.path.join(SOURCE, "configs", "compare_grouped_cpso_pso_ga.json")


class NotebookUse(unittest.TestCase):
    """Issue 25 item 7: Ctrl-C, a progress callback, swarm histories as arrays."""

    def test_ctrl_c_stops_the_run_and_raises_keyboard_interrupt_leaving_no_folder(self):
        import signal
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "out")
            child = subprocess.Popen([sys.executable, "-c", INTERRUPTED_CHILD, QUICKSTART, out],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            try:
                self.assertEqual(child.stdout.readline().strip(), "running")
                child.send_signal(signal.SIGINT)
                # Without the stop the tune would run for hours: a timeout here is the failure.
                rest, err = child.communicate(timeout=120)
            finally:
                if child.poll() is None:
                    child.kill()
                    child.wait()
            self.assertEqual(child.returncode, 0, err)
            self.assertEqual(rest.split("\n")[:2], ["KeyboardInterrupt", "then 60"], err)
            self.assertFalse(os.path.exists(out))
            self.assertEqual([n for n in os.listdir(tmp) if ".partial-" in n], [])  # no staging folder left

    def test_progress_is_called_with_evaluations_budget_and_best(self):
        calls = []
        r = cicada.run(QUICKSTART, set={"task.max_evaluations": 120}, progress=lambda *a: calls.append(a))
        self.assertTrue(calls)
        self.assertEqual(calls[-1], (120, 120, r["best_fitness"]))
        done = [c[0] for c in calls]
        self.assertEqual(done, sorted(done))
        self.assertTrue(all(c[1] == 120 for c in calls))

    def test_an_exception_in_progress_stops_the_run_and_is_raised(self):
        def refuse(done, budget, best):
            raise ValueError(f"enough at {done}")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "out")
            with self.assertRaisesRegex(ValueError, "enough at 60"):
                cicada.run(QUICKSTART, set=BUDGET, out=out, progress=refuse)
        with self.assertRaisesRegex(TypeError, "progress: a callable"):
            cicada.run(QUICKSTART, set=BUDGET, progress=3)

    def test_a_compare_reports_the_evaluations_of_its_finished_runs(self):
        calls = []
        r = cicada.run(COMPARE, set={"task.runs": 2, "task.max_evaluations": 100}, progress=lambda *a: calls.append(a))
        done, budget, best = calls[-1]
        self.assertEqual((done, budget), (4 * 2 * 100, 4 * 2 * 100))
        self.assertNotEqual(best, best)  # NaN: the methods have no common best
        # Swarm histories of the two cooperative methods, by file name, as arrays.
        self.assertEqual(sorted(r["swarms"]), ["swarms_cpso.csv", "swarms_rpcpso.csv"])
        cpso = r["swarms"]["swarms_cpso.csv"]
        self.assertEqual(sorted(cpso), ["generation", "swarm0", "swarm1", "swarm2", "swarm3"])
        self.assertIsInstance(cpso["swarm0"], np.ndarray)

    def test_a_tunes_swarm_histories_are_arrays_of_its_swarms_csv(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "out")
            r = cicada.run(CPSO_TUNE, out=out)
            self.assertEqual(r["swarms_file"], "swarms.csv")
            on_disk = read_csv(os.path.join(out, "swarms.csv"))
        self.assertEqual(sorted(r["swarms"]), sorted(on_disk))
        for name, column in on_disk.items():
            np.testing.assert_array_equal(r["swarms"][name], column)
        self.assertIsNone(cicada.run(QUICKSTART, set=BUDGET)["swarms"])  # PSO: one swarm, no histories

    def test_without_numpy_the_columns_are_lists(self):
        code = ("import sys; sys.modules['numpy'] = None\n"
                "import cicada, json\n"
                "r = cicada.run(json.loads(sys.argv[1]))\n"
                "ts, sw = r['timeseries'], r['swarms']\n"
                "print(type(ts['f.f']).__name__, type(sw['swarm0']).__name__, len(ts['t']), type(ts['t'][0]).__name__)\n")
        p = subprocess.run([sys.executable, "-c", code, json.dumps(CPSO_TUNE)], capture_output=True, text=True)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(p.stdout.strip(), "list list 2 float")

    def test_a_tunes_start_point_flight_is_returned_beside_the_best(self):
        r = cicada.run(QUICKSTART, set=BUDGET)
        start = r["start_timeseries"]
        self.assertEqual(sorted(start), sorted(r["timeseries"]))
        e = np.abs(start["reference.r"][1:] - start["plant.y"][1:])
        self.assertAlmostEqual(e.sum(), r["start_fitness"], delta=1e-9 * r["start_fitness"])


class FmuPlant(unittest.TestCase):
    """An FMU as a plant from Python (issue 24): the CSTR FMU that the build makes (tests/fmus)."""

    FMU = os.path.join(os.path.dirname(os.environ.get("CICADA_TEST_PLUGIN_DIR", "")), "fmus", "cstr.fmu")
    CONFIG = os.path.join(SOURCE, "configs", "fmu_cstr_pid_cpso.json")

    def setUp(self):
        if not os.path.isfile(self.FMU):
            self.skipTest("no cstr.fmu in the build (cicada_fmi not built)")
        self.tmp = tempfile.TemporaryDirectory()
        os.environ["XDG_CACHE_HOME"] = os.path.join(self.tmp.name, "cache")  # not the user's FMU cache

    def tearDown(self):
        del os.environ["XDG_CACHE_HOME"]
        self.tmp.cleanup()

    def test_a_tune_on_an_fmu_plant_gives_the_clis_best_and_flight(self):
        overrides = {"components.plant.params.file": self.FMU, "task.max_evaluations": 60}
        r = cicada.run(self.CONFIG, set=overrides, threads=2)
        out = os.path.join(self.tmp.name, "cli")
        p = cli("run", self.CONFIG, "--set", "components.plant.params.file=" + self.FMU,
                "--set", "task.max_evaluations=60", "--quiet", "--out", out)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(out, "metrics.json")) as f:
            self.assertEqual(r["best_fitness"], json.load(f)["best_fitness"])
        want = read_csv(os.path.join(out, "timeseries.csv"))
        self.assertTrue(np.array_equal(r["timeseries"]["plant.T"], want["plant.T"]))
        self.assertGreater(len(want["plant.T"]), 500)

    def test_describe_an_fmu_as_the_cli_does(self):
        d = cicada.describe(self.FMU)
        c = cli("describe", self.FMU)
        self.assertEqual(c.returncode, 0, c.stderr)
        self.assertEqual(d, json.loads(c.stdout))
        self.assertEqual(sorted(p["name"] for p in d["outputs"]), ["T", "cA"])


if __name__ == "__main__":
    unittest.main(verbosity=2)
