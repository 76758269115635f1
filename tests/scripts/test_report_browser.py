"""report.html opened in a real browser (headless Chromium): the page loads with no console
message and no script error, every chart has drawn (a painted canvas with the series count the
page's data holds), and a screenshot lands in CICADA_SCREENSHOT_DIR (docs/report.md).

The runs are small (a tune of 300 evaluations, a compare of 3 x 3 runs, a simulate, a fit of 200
samples). The compare's page must hold the overlay of the methods' best runs, the fit's its s
search and predicted-against-measured charts, with the expected series counts. Without
chromium the tests are skipped (exit 77) with a note: `./.ci/setup --tests` installs it.
Environment: CICADA_CLI, CICADA_SOURCE_DIR, CICADA_SCREENSHOT_DIR. Argument: Tune, Compare, Simulate or Fit.
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

CLI = os.environ["CICADA_CLI"]
SOURCE = os.environ["CICADA_SOURCE_DIR"]
SHOTS = os.environ.get("CICADA_SCREENSHOT_DIR", tempfile.gettempdir())
QUICKSTART = os.path.join(SOURCE, "configs", "quickstart_narx_pid_pso.json")
COMPARE = os.path.join(SOURCE, "configs", "compare_narx_pid_pso_vs_nlopt.json")


def chromium():
    for name in ("chromium", "chromium-browser", "chromium-headless-shell"):
        path = shutil.which(name)
        if path:
            return path
    return None


def browse(report, *extra):
    """Runs headless Chromium on the file; returns (stdout, stderr)."""
    profile = tempfile.mkdtemp(prefix="cicada-chromium-")
    try:
        r = subprocess.run([chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                            "--user-data-dir=" + profile, "--enable-logging=stderr", "--v=0",
                            "--virtual-time-budget=10000", *extra, "file://" + os.path.abspath(report)],
                           capture_output=True, text=True, timeout=120)
        return r.stdout, r.stderr
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def run(args, cwd):
    r = subprocess.run([CLI, "run", *args, "--quiet"], cwd=cwd, capture_output=True, text=True, timeout=300)
    if r.returncode != 0:
        raise AssertionError("cicada run failed: " + r.stderr)


class ReportInBrowser(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="cicada-report-browser-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def check_report(self, name, expect=None):
        """expect: {chart title: series count} that must be among the drawn charts."""
        report = os.path.join(self.dir, "out", "report.html")
        with open(report) as f:
            html = f.read()
        data = re.search(r'<script type="application/json" id="report-data">(.*?)</script>', html, re.S)
        charts = json.loads(data.group(1))
        self.assertGreater(len(charts), 0)
        dom, log = browse(report, "--dump-dom")
        status = re.search(r'<div id="report-status" data-state="([a-z]+)">(.*?)</div>', dom, re.S)
        self.assertIsNotNone(status, "no #report-status in the DOM")
        self.assertEqual(status.group(1), "drawn", "the drawing script did not finish")
        drawn = json.loads(status.group(2).replace("&quot;", '"').replace("&amp;", "&"))
        self.assertEqual(drawn["errors"], [])
        console = [line for line in log.splitlines() if ":CONSOLE" in line]
        self.assertEqual(console, [], "console messages")
        self.assertEqual(len(drawn["charts"]), len(charts))
        for want, got in zip(charts, drawn["charts"]):
            self.assertEqual(got["series"], len(want["labels"]) - 1, want["title"])
            self.assertTrue(got["painted"], want["title"] + ": nothing painted")
        titles = {c["title"]: got["series"] for c, got in zip(charts, drawn["charts"])}
        for title, series in (expect or {}).items():
            self.assertIn(title, titles, "no chart " + title)
            self.assertEqual(titles[title], series, title)
        shot = os.path.join(SHOTS, "report_" + name + ".png")
        browse(report, "--screenshot=" + shot, "--window-size=1200,2400", "--hide-scrollbars")
        self.assertTrue(os.path.getsize(shot) > 10000, "screenshot " + shot)

    def test_tune(self):
        run([QUICKSTART, "--out", "out", "--set", "task.max_evaluations=300",
             "--set", "task.optimizer.params.generations=10"], self.dir)
        self.check_report("tune")

    def test_compare(self):
        run([COMPARE, "--out", "out", "--set", "task.runs=3"], self.dir)
        # The best runs overlaid: the objective's pair (the shared reference once, each of the 3
        # methods' plant.y), then each method's u.
        self.check_report("compare", {"reference.r, plant.y": 4, "controller.u": 3})

    def test_fit(self):
        with open(os.path.join(self.dir, "data.csv"), "w") as f:
            f.write("x1,x2,y [m]\n")
            for i in range(200):
                x1, x2 = math.sin(0.37 * i), math.cos(0.11 * i)
                f.write("%.6f,%.6f,%.6f\n" % (x1, x2, x1 * x1 + 0.5 * x2))
        config = {"name": "fit", "task": {"kind": "fit", "data": "data.csv", "inputs": ["x1", "x2"],
                                          "outputs": ["y [m]"], "s_range": [4, 9]}}
        with open(os.path.join(self.dir, "fit.json"), "w") as f:
            json.dump(config, f)
        run(["fit.json", "--out", "out"], self.dir)
        # The s search (criterion and the output's validation RMSE), the centres, and the scatter
        # of predicted against measured with its line.
        self.check_report("fit", {"Validation criterion and errors against s": 2, "Centres against s": 1,
                                  "y [m]: predicted against measured (validation split)": 2})

    def test_simulate(self):
        with open(QUICKSTART) as f:
            config = json.load(f)
        config["task"] = {"kind": "simulate", "tracking": [{"reference": "reference.r", "output": "plant.y"}]}
        path = os.path.join(self.dir, "sim.json")
        with open(path, "w") as f:
            json.dump(config, f)
        run([path, "--out", "out"], self.dir)
        self.check_report("simulate")


if __name__ == "__main__":
    if chromium() is None:
        print("skipped: chromium is not installed (./.ci/setup --tests installs it)")
        sys.exit(77)
    case = sys.argv.pop(1) if len(sys.argv) > 1 else None
    suite = unittest.TestLoader().loadTestsFromName("test_" + case.lower(), ReportInBrowser) if case else \
        unittest.TestLoader().loadTestsFromTestCase(ReportInBrowser)
    sys.exit(0 if unittest.TextTestRunner(verbosity=2).run(suite).wasSuccessful() else 1)
