"""Signals always stop a run (issue 22, class 6), through the CLI.

- A run whose integrator takes tiny steps (simulation.max_step = 1e-10, RK4: 10^9 derivative
  evaluations per major step) stops on SIGTERM with exit 143 and leaves no folder: the stop is
  seen inside the integration, not only between major steps.
- A second SIGTERM or SIGHUP ends the process at once (128 + that signal) while the first one's
  stop is stuck (here in a gnuplot that ignores the SIGTERM cicada forwards), and the staging
  folder goes with it.
- A max_step that would need more than 10^9 integrator steps is refused (exit 2), naming the count.

Bounds are generous (20 s) so that the tests do not depend on the machine's speed; nothing is timed.
Environment: CICADA_CLI (the cicada binary), CICADA_SOURCE_DIR.
"""
import json
import os
import signal
import subprocess
import tempfile
import time
import unittest

CLI = os.environ["CICADA_CLI"]
SOURCE = os.environ["CICADA_SOURCE_DIR"]
BOUND = 20.0  # seconds: how long a stopped run may take to exit


def tiny_step_config(t_end, max_step=1e-10):
    return {
        "components": {
            "reference": {"type": "step"},
            "controller": {"type": "pid", "params": {"kp": 1.0, "dt": 0.1}},
            "plant": {"type": "lag1", "params": {"tau": 2.0}},
        },
        "connections": ["reference.r -> controller.r", "plant.y -> controller.y", "controller.u -> plant.u"],
        "simulation": {"t_end": t_end, "dt": 0.1, "integrator": "rk4", "max_step": max_step,
                       "log": ["reference.r", "plant.y"]},
        "task": {"kind": "simulate"},
    }


def wait_for(condition, bound=BOUND):
    end = time.monotonic() + bound
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.02)
    return condition()


def read(path):
    with open(path) as f:
        return f.read()


def partials(folder):
    return [n for n in os.listdir(folder) if "partial" in n]


class StopSignals(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="cicada-stop-")
        self.dir = self.tmp.name
        self.children = []

    def tearDown(self):
        self.kill_fake_gnuplot()  # before the folder with its pid file goes
        for p in self.children:
            if p.poll() is None:
                p.kill()
                p.wait()
        self.tmp.cleanup()

    def start(self, config_path, env=None):
        log = open(os.path.join(self.dir, "log"), "w")
        p = subprocess.Popen([CLI, "run", config_path, "--out", os.path.join(self.dir, "out"), "--quiet", "--plots", "png"],
                             cwd=self.dir, stdout=log, stderr=subprocess.STDOUT, env=env)
        log.close()
        self.children.append(p)
        return p

    def write_config(self, config):
        path = os.path.join(self.dir, "cfg.json")
        with open(path, "w") as f:
            json.dump(config, f)
        return path

    def staging(self, p):
        return os.path.join(self.dir, ".out.partial-%d-1" % p.pid)  # the first run folder of that process

    def test_sigterm_stops_a_run_inside_a_tiny_step_integration(self):
        # 0.1 s at max_step 1e-10: 10^9 RK4 steps, hours of work, yet within the refusal limit.
        p = self.start(self.write_config(tiny_step_config(0.1)))
        self.assertTrue(wait_for(lambda: os.path.isdir(self.staging(p))), "the run never started")
        time.sleep(0.3)  # into the integration (the stop must work whenever it comes)
        self.assertIsNone(p.poll(), "the run ended by itself")
        p.send_signal(signal.SIGTERM)
        try:
            code = p.wait(timeout=BOUND)
        except subprocess.TimeoutExpired:
            self.fail("SIGTERM did not stop the run within %g s" % BOUND)
        self.assertEqual(code, 143, read(os.path.join(self.dir, "log")))
        self.assertFalse(os.path.exists(os.path.join(self.dir, "out")))
        self.assertEqual(partials(self.dir), [])
        self.assertIn("interrupted by SIGTERM", read(os.path.join(self.dir, "log")))

    def fake_gnuplot(self):
        """A gnuplot first in PATH that notes the SIGTERM cicada forwards and goes on for ever."""
        bin_dir = os.path.join(self.dir, "bin")
        os.mkdir(bin_dir)
        script = os.path.join(bin_dir, "gnuplot")
        with open(script, "w") as f:
            f.write("#!/bin/sh\ntrap 'touch \"%s/got-term\"' TERM\necho $$ > '%s/gnuplot.pid'\n"
                    "while :; do sleep 0.1; done\n" % (self.dir, self.dir))
        os.chmod(script, 0o755)
        env = dict(os.environ)
        env["PATH"] = bin_dir + ":" + env.get("PATH", "/usr/bin:/bin")
        return env

    def kill_fake_gnuplot(self):
        try:
            pid = int(read(os.path.join(self.dir, "gnuplot.pid")))
            os.kill(pid, signal.SIGKILL)
        except (OSError, ValueError):
            pass

    def second_signal_case(self, second):
        with open(os.path.join(SOURCE, "configs", "quickstart_narx_pid_pso.json")) as f:
            config = json.load(f)
        config["task"] = {"kind": "simulate"}
        p = self.start(self.write_config(config), env=self.fake_gnuplot())
        self.assertTrue(wait_for(lambda: os.path.exists(os.path.join(self.dir, "gnuplot.pid"))), "gnuplot never ran")
        staging = self.staging(p)
        self.assertTrue(os.path.isdir(staging))
        p.send_signal(signal.SIGTERM)
        self.assertTrue(wait_for(lambda: os.path.exists(os.path.join(self.dir, "got-term"))), "first stop not handled")
        self.assertIsNone(p.poll(), "the first SIGTERM alone ended the run: nothing left to test")
        p.send_signal(second)
        try:
            code = p.wait(timeout=BOUND)
        except subprocess.TimeoutExpired:
            self.fail("the second signal did not end the process within %g s" % BOUND)
        self.assertEqual(code, 128 + second)
        self.assertFalse(os.path.exists(staging), "the staging folder was left behind")
        self.assertEqual(partials(self.dir), [])
        self.assertFalse(os.path.exists(os.path.join(self.dir, "out")))

    def test_a_second_sigterm_ends_at_once_and_removes_the_staging_folder(self):
        self.second_signal_case(signal.SIGTERM)

    def test_a_sighup_after_a_sigterm_ends_at_once_and_removes_the_staging_folder(self):
        self.second_signal_case(signal.SIGHUP)

    def test_a_max_step_that_needs_too_many_steps_is_refused_naming_the_count(self):
        # 2 s at 1e-10: 2e10 integrator steps, over the 1e9 limit.
        path = self.write_config(tiny_step_config(2.0))
        r = subprocess.run([CLI, "run", path, "--out", os.path.join(self.dir, "out"), "--quiet"], cwd=self.dir,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
        self.assertEqual(r.returncode, 2, r.stdout)
        self.assertIn("simulation.max_step = 1e-10", r.stdout)
        self.assertIn("2e+10 integrator steps", r.stdout)
        self.assertIn("cfg.json", r.stdout)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "out")))
        self.assertEqual(partials(self.dir), [])
        # At the limit it is accepted (validate only: such a run would take hours).
        r = subprocess.run([CLI, "validate", self.write_config(tiny_step_config(0.1))], cwd=self.dir,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stdout)


if __name__ == "__main__":
    unittest.main()
