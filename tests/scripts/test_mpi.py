"""cicada-mpi (issue 15, docs/mpi.md): the numbers of `cicada run --threads 1` for any ranks x
threads, a failed or killed rank ends the run with an error naming it and no results folder, and
ranks that load different plugins are refused at start-up.

Run by ctest (label mpi) with CICADA_CLI, CICADA_MPI (the cicada-mpi executable), MPIEXEC and
CICADA_SOURCE_DIR in the environment. Each case is small: a few hundred evaluations.
"""
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import unittest

CLI = os.environ.get("CICADA_CLI", "")
MPI_HOST = os.environ.get("CICADA_MPI", "")
MPIEXEC = os.environ.get("MPIEXEC", "mpirun")
SOURCE = os.environ.get("CICADA_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
# Root in CI containers, more ranks than cores, and no network: shared memory between the ranks,
# without the cross-memory attach (ptrace) that containers often forbid.
MPI_FLAGS = ["--allow-run-as-root", "--oversubscribe", "--mca", "btl", "self,vader",
             "--mca", "btl_vader_single_copy_mechanism", "none"]
TIMEOUT = 120

SPHERE = {
    "name": "mpi_sphere",
    "components": {"f": {"type": "sphere", "params": {"dim": 6}}},
    "simulation": {"t_end": 1.0, "dt": 1.0, "log": ["f.f"]},
    "task": {"kind": "tune", "objective": {"signal": "f.f"}, "best_signals": True,
             "optimizer": {"type": "pso", "params": {"swarm_size": 17, "generations": 30}},
             "max_evaluations": 400, "seed": 5},
}

# Keys that say how or how fast it ran, not what came out.
RUN_KEYS = {"ranks", "threads", "wall_time_s", "total_wall_time_s", "evaluations_per_second"}


def strip(value):
    """A metrics.json (or resolved config) without the fields that say how or how fast it ran."""
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if k not in RUN_KEYS}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def run(cmd, env=None):
    full_env = dict(os.environ)
    full_env.update(env or {})
    return subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, env=full_env)


def mpirun(ranks, args, env=None):
    return run([MPIEXEC] + MPI_FLAGS + ["-n", str(ranks), MPI_HOST] + args, env)


class MpiCase(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="cicada_mpi_")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def write_config(self, config):
        path = os.path.join(self.tmp, config["name"] + ".json")
        with open(path, "w") as f:
            json.dump(config, f)
        return path

    def folder_files(self, folder):
        """Every file of a run folder but the plots, as text (metrics and resolved config stripped)."""
        out = {}
        for name in sorted(os.listdir(folder)):
            if name.endswith(".png") or name == "report.html":  # the report shows wall times
                continue
            with open(os.path.join(folder, name)) as f:
                text = f.read()
            if name.endswith(".json"):
                out[name] = strip(json.loads(text))
            elif name.endswith(".md"):  # the stamp line says the host, workers and seconds
                out[name] = [line for line in text.splitlines() if not line.startswith("Produced by")]
            else:
                out[name] = text
        return out

    def check_same_as_one_thread(self, config, layouts, extra=()):
        """The run folder of `cicada run --threads 1` against cicada-mpi's for each (ranks, threads)
        or (ranks, threads, hand-out mode: CICADA_MPI_HAND_OUT)."""
        reference = os.path.join(self.tmp, "threads1")
        r = run([CLI, "run", config, "--out", reference, "--threads", "1", "--quiet"] + list(extra))
        self.assertEqual(r.returncode, 0, r.stderr)
        want = self.folder_files(reference)
        for layout in layouts:
            ranks, threads, mode = (tuple(layout) + ("auto",))[:3]
            out = os.path.join(self.tmp, f"ranks{ranks}x{threads}_{mode}")
            r = mpirun(ranks, ["run", config, "--out", out, "--threads", str(threads), "--quiet"] + list(extra),
                       {"CICADA_MPI_HAND_OUT": mode})
            self.assertEqual(r.returncode, 0, r.stderr)
            got = self.folder_files(out)
            what = f"{ranks} ranks x {threads} threads, {mode} hand-out"
            self.assertEqual(sorted(got), sorted(want), f"{what}: other files")
            for name in want:
                self.assertEqual(got[name], want[name], f"{what}: {name} differs")
            with open(os.path.join(out, "metrics.json")) as f:
                m = json.load(f)
            self.assertEqual(m["ranks"], ranks)
            self.assertEqual(m["threads"], threads)
        return want


class TestTune(MpiCase):
    def test_sphere_bit_identical(self):
        # 17 candidates a batch: even slices of 9 + 8, and 6 + 6 + 5 (3 ranks), unequal on purpose;
        # in chunks, whoever is idle takes the next ones, so who scores what differs from run to run
        layouts = [(2, 1, "static"), (3, 1, "static"), (2, 2, "static"),
                   (2, 1, "dynamic"), (3, 1, "dynamic"), (3, 2, "dynamic")]
        want = self.check_same_as_one_thread(self.write_config(SPHERE), layouts)
        self.assertIn("best_signals.csv", want)  # captures travel back from the ranks too
        self.assertEqual(want["metrics.json"]["evaluations"], 400)


class TestTuneClosedLoop(MpiCase):
    def test_narx_pid_bit_identical(self):
        config = os.path.join(SOURCE, "configs", "quickstart_narx_pid_pso.json")
        extra = ["--set", "task.max_evaluations=150", "--set", "task.best_signals=true"]
        self.check_same_as_one_thread(config, [(2, 1), (3, 2, "dynamic"), (2, 1, "static")], extra)

    def test_bad_hand_out_mode_is_refused(self):
        config = os.path.join(SOURCE, "configs", "quickstart_narx_pid_pso.json")
        out = os.path.join(self.tmp, "out")
        r = mpirun(2, ["run", config, "--out", out, "--quiet"], {"CICADA_MPI_HAND_OUT": "round_robin"})
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("CICADA_MPI_HAND_OUT='round_robin': expected auto, static or dynamic", r.stderr)
        self.assertFalse(os.path.exists(out))


class TestShaped(MpiCase):
    def test_shaped_plant_bit_identical(self):
        """A component shaped by its file (ABI 1.5, tests/plugins/shaped): each rank probes it itself,
        resolves the file against the config's folder, and the results are one thread's."""
        plugins = os.path.join(os.environ.get("CICADA_TEST_PLUGIN_DIR", ""), "shaped")
        if not os.path.isdir(plugins):
            self.skipTest("CICADA_TEST_PLUGIN_DIR/shaped is not built")
        with open(os.path.join(self.tmp, "tank.shape"), "w") as f:
            json.dump({"inputs": [{"name": "u"}], "outputs": [{"name": "y", "depends_on": []}], "states": 1,
                       "parameters": [{"name": "k", "default": 2, "lo": 0, "hi": 5}]}, f)
        config = self.write_config({
            "name": "mpi_shaped", "plugin_paths": [plugins],
            "components": {"s": {"type": "step", "params": {"initial": 1, "t_step": 0}},
                           "target": {"type": "step", "params": {"initial": 0.5, "final": 0.5, "t_step": 0}},
                           "plant": {"type": "shaped", "params": {"file": "tank.shape", "group": "tank"}}},
            "connections": ["s.r -> plant.u"],
            "simulation": {"t_end": 4, "dt": 0.1, "integrator": "rk4"},
            "task": {"kind": "tune", "seed": 3, "max_evaluations": 60,
                     "objective": {"metric": "sae", "reference": "target.r", "output": "plant.y"},
                     "optimizer": {"type": "cpso", "params": {"swarm_size": 6, "generations": 10}}}})
        want = self.check_same_as_one_thread(config, [(2, 1)])
        self.assertEqual(want["config.resolved.json"]["components"]["plant"]["params"]["file"],
                         os.path.join(self.tmp, "tank.shape"))


class TestFmu(MpiCase):
    def test_pid_on_fmu_plant_bit_identical(self):
        """The committed worked example (a PID tuned by CPSO on the CSTR as an FMI 2.0 FMU in model
        exchange under CVODE): 2 ranks, static and dynamic hand-out, give one thread's files."""
        fmu = os.path.join(os.path.dirname(os.environ.get("CICADA_TEST_PLUGIN_DIR", "")), "fmus", "cstr.fmu")
        if not os.path.isfile(fmu):
            self.skipTest("the test FMUs are not built (no libzip or pugixml)")
        config = os.path.join(SOURCE, "configs", "fmu_cstr_pid_cpso.json")
        extra = ["--set", "components.plant.params.file=" + fmu, "--set", "task.max_evaluations=120",
                 "--set", "task.optimizer.params.generations=6"]
        want = self.check_same_as_one_thread(config, [(2, 1, "static"), (2, 1, "dynamic")], extra)
        self.assertEqual(want["config.resolved.json"]["components"]["plant"]["params"]["file"], fmu)
        self.assertEqual(want["metrics.json"]["evaluations"], 120)


class TestCompare(MpiCase):
    def test_grouped_bit_identical(self):
        config = os.path.join(SOURCE, "configs", "compare_grouped_cpso_pso_ga.json")
        extra = ["--set", "task.runs=3", "--set", "task.max_evaluations=300"]
        want = self.check_same_as_one_thread(config, [(2, 1), (3, 2)], extra)
        self.assertEqual(len(want["metrics.json"]["methods"]), 4)


class TestFaults(MpiCase):
    def assert_no_results(self, out):
        self.assertFalse(os.path.exists(out), "a results folder was written")
        visible = [n for n in os.listdir(self.tmp) if not n.startswith(".")]
        self.assertEqual(sorted(visible), ["mpi_sphere.json"], "something that looks like results was left")
        for hidden in set(os.listdir(self.tmp)) - set(visible):  # rank 0 killed: its staging says partial
            self.assertIn(".partial-", hidden)

    def test_failed_rank_names_rank_and_host(self):
        for mode in ("static", "dynamic"):
            with self.subTest(mode=mode):
                config, out = self.write_config(SPHERE), os.path.join(self.tmp, "out")
                r = mpirun(3, ["run", config, "--out", out, "--quiet"],
                           {"CICADA_TEST_FAIL_RANK": "2", "CICADA_MPI_HAND_OUT": mode})
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn(f"error: rank 2 (host {socket.gethostname()}): evaluation failed", r.stderr)
                self.assert_no_results(out)

    def test_killed_rank_ends_run(self):
        for mode in ("static", "dynamic"):
            with self.subTest(mode=mode):
                config, out = self.write_config(SPHERE), os.path.join(self.tmp, "out")
                r = mpirun(2, ["run", config, "--out", out, "--quiet"],
                           {"CICADA_TEST_KILL_RANK": "1", "CICADA_MPI_HAND_OUT": mode})
                self.assertNotEqual(r.returncode, 0, r.stderr)
                # mpirun's own report: "process rank 1 with PID ... on node HOST exited on signal 9 (Killed)"
                self.assertRegex(r.stderr, r"rank 1 .*on node \S+ exited on signal 9")
                self.assert_no_results(out)


class TestStaging(MpiCase):
    """Issue 22, class 10: a SIGKILLed rank leaves no staging folder on rank 0; and where rank 0
    itself is SIGKILLed (nothing can clean up then), the next run into the folder removes what it
    left, saying so."""

    def staging(self):
        return [n for n in os.listdir(self.tmp) if ".partial-" in n]

    def test_a_killed_rank_leaves_no_staging_folder(self):
        config, out = self.write_config(SPHERE), os.path.join(self.tmp, "out")
        r = mpirun(2, ["run", config, "--out", out, "--quiet"], {"CICADA_TEST_KILL_RANK": "1"})
        self.assertNotEqual(r.returncode, 0, r.stderr)
        self.assertFalse(os.path.exists(out))
        self.assertEqual(self.staging(), [], r.stderr)

    def test_what_a_killed_rank_0_left_is_removed_by_the_next_run(self):
        long_tune = json.loads(json.dumps(SPHERE))
        long_tune["task"]["optimizer"]["params"]["generations"] = 10**7
        long_tune["task"]["max_evaluations"] = 10**9
        config, out = self.write_config(long_tune), os.path.join(self.tmp, "out")
        p = subprocess.Popen([MPIEXEC] + MPI_FLAGS + ["-n", "2", MPI_HOST, "run", config, "--out", out, "--quiet"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + TIMEOUT
        while p.poll() is None and not self.staging() and time.monotonic() < deadline:
            time.sleep(0.01)
        left = self.staging()
        self.assertEqual(len(left), 1, left)
        rank0 = int(left[0].split(".partial-")[1].split("-")[0])  # .out.partial-<pid>-<n>: rank 0's pid
        os.kill(rank0, 9)
        p.communicate(timeout=TIMEOUT)
        self.assertEqual(self.staging(), left, "rank 0 was killed outright: its staging folder stays")
        self.assertFalse(os.path.exists(out))
        r = mpirun(2, ["run", self.write_config(SPHERE), "--out", out, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(f"note: removed what killed runs left beside {out}: {left[0]}\n", r.stderr)
        self.assertEqual(self.staging(), [])
        self.assertTrue(os.path.exists(os.path.join(out, "metrics.json")))


class TestIsolation(MpiCase):
    """task.isolate (--isolate) under cicada-mpi: a plugin that crashes costs a candidate on
    whichever rank scored it, not the run, and every failed candidate is named in metrics.json."""

    def test_a_crashing_candidate_is_a_failed_candidate_on_every_rank(self):
        config = self.write_config({
            "name": "mpi_crash",
            "components": {"f": {"type": "test_crash", "params": {"mode": "segfault", "above": 0.3}}},
            "simulation": {"t_end": 1, "dt": 0.5},
            "task": {"kind": "tune", "objective": {"signal": "f.y"}, "seed": 3,
                     "optimizer": {"type": "pso", "params": {"swarm_size": 8, "generations": 3}},
                     "tunables": {"bounds": {"f.level": [-1, 1]}}}})
        env = {"CICADA_PLUGIN_PATH": os.environ.get("CICADA_TEST_PLUGIN_DIR", "")}
        reference = os.path.join(self.tmp, "one")
        r = run([CLI, "run", config, "--isolate", "--threads", "1", "--quiet", "--out", reference], env)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(reference, "metrics.json")) as f:
            want = json.load(f)
        self.assertGreater(want["failed"], 0)
        for mode in ("static", "dynamic"):
            with self.subTest(mode=mode):
                out = os.path.join(self.tmp, "mpi_" + mode)
                r = mpirun(2, ["run", config, "--isolate", "--threads", "1", "--quiet", "--out", out],
                           dict(env, CICADA_MPI_HAND_OUT=mode))
                self.assertEqual(r.returncode, 0, r.stderr)
                with open(os.path.join(out, "metrics.json")) as f:
                    got = json.load(f)
                for key in ("evaluations", "failed", "failed_candidates", "best_fitness", "best_parameters_flat"):
                    self.assertEqual(got.get(key), want.get(key), key)


class TestStopsAndCommands(MpiCase):
    """Issue 22, class 10: a stop from outside exits 128 + signal without blaming a rank, and
    cicada's other commands are named as cicada's."""

    def test_other_commands_are_cicadas(self):
        config = self.write_config(SPHERE)
        for args in (["validate", config], ["new", "plant", "x"], ["plugins"]):
            with self.subTest(command=args[0]):
                r = mpirun(2, args)
                self.assertEqual(r.returncode, 2, r.stderr)
                says = f"error: '{args[0]}' is a command of cicada, not of cicada-mpi"
                self.assertEqual(r.stderr.count(says), 1, r.stderr)  # rank 0 alone says it
                self.assertIn(f"use: cicada {args[0]}", r.stderr)

    def test_signal_exits_128_plus_signal_without_blaming_a_rank(self):
        long_tune = json.loads(json.dumps(SPHERE))
        long_tune["task"]["optimizer"]["params"]["generations"] = 10**7
        long_tune["task"]["max_evaluations"] = 10**9
        long_tune["task"]["best_signals"] = False
        config, out = self.write_config(long_tune), os.path.join(self.tmp, "out")
        # mpirun (Open MPI 4.1) ends the job with SIGTERM to every rank on either signal and exits 1
        # itself whatever rank 0 returned (143, as cicada): its status is only checked to be non-zero.
        for signal in (15, 2):
            with self.subTest(signal=signal):
                p = subprocess.Popen([MPIEXEC] + MPI_FLAGS + ["-n", "2", MPI_HOST, "run", config, "--out", out, "--quiet"],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                # Running once rank 0's staging folder is there: the stop then lands inside the task.
                while p.poll() is None and not any(".partial-" in n for n in os.listdir(self.tmp)):
                    time.sleep(0.01)
                p.send_signal(signal)
                _, err = p.communicate(timeout=TIMEOUT)
                self.assertNotEqual(p.returncode, 0, err)
                self.assertIn("interrupted by SIGTERM: stopped, nothing written", err)
                for blame in ("died", "exited on signal", "killed"):
                    self.assertNotIn(blame, err)
                # The checkpoint stays for --resume; no results, no staging folder.
                left = [n for n in os.listdir(self.tmp) if n != "mpi_sphere.json" and not n.endswith(".checkpoint")]
                self.assertEqual(left, [], "a folder was left")


class TestStartUpCheck(MpiCase):
    def other_install(self, change):
        """A copy of cicada-mpi whose plugin folder is the build's, with `change` applied to the
        library that provides sphere (cicada_test_functions.so)."""
        bin_dir = os.path.join(self.tmp, "other", "bin")
        plugins = os.path.join(self.tmp, "other", "lib", "cicada", "plugins")
        os.makedirs(bin_dir)
        os.makedirs(plugins)
        shutil.copy(MPI_HOST, bin_dir)
        built = os.path.join(os.path.dirname(os.path.dirname(MPI_HOST)), "lib", "cicada", "plugins")
        for name in os.listdir(built):
            if name != "cicada_test_functions.so":
                os.symlink(os.path.join(built, name), os.path.join(plugins, name))
        change(os.path.join(built, "cicada_test_functions.so"), os.path.join(plugins, "cicada_test_functions.so"))
        return os.path.join(bin_dir, os.path.basename(MPI_HOST))

    def mpmd(self, other):
        config, out = self.write_config(SPHERE), os.path.join(self.tmp, "out")
        args = ["run", config, "--out", out, "--quiet"]
        r = run([MPIEXEC] + MPI_FLAGS + ["-n", "1", MPI_HOST] + args + [":", "-n", "1", other] + args)
        self.assertFalse(os.path.exists(out))
        return r

    def test_other_build_of_a_plugin_is_refused(self):
        def rebuilt(src, dst):  # the same component and version, other bytes
            shutil.copy(src, dst)
            with open(dst, "ab") as f:
                f.write(b"\0")
        r = self.mpmd(self.other_install(rebuilt))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("component '", r.stderr)
        self.assertIn(f"differs: rank 0 loaded version", r.stderr)
        self.assertIn(f"rank 1 (host {socket.gethostname()}) version", r.stderr)

    def test_missing_plugin_is_refused(self):
        r = self.mpmd(self.other_install(lambda src, dst: None))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(f"error: rank 1 (host {socket.gethostname()}) could not load the experiment", r.stderr)
        self.assertIn("sphere", r.stderr)


if __name__ == "__main__":
    if not MPI_HOST or not os.path.exists(MPI_HOST) or not shutil.which(MPIEXEC):
        print("skipped: cicada-mpi or mpirun is missing (MPI was not found at configure time: install libopenmpi-dev)")
        sys.exit(77)
    unittest.main(verbosity=2)
