"""scripts/bsm1_identify.py and scripts/bsm1_plots.py (Table 6, Figs. 5-6 of the BSM1
identification): the split of the two-month record, the convergence measure, the reading of a
compare checkpoint entry, the recovery's refinement box, the Fig. 5 pairing of data and run, the Fig. 6 swarm file, and the
refusal of input that is not what they need (exit 2)."""
import json
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, str(REPO / "scripts"))
import bsm1_identify  # noqa: E402
import bsm1_plots  # noqa: E402
import bsm1_recover  # noqa: E402

PLOTS = REPO / "scripts" / "bsm1_plots.py"
SENSORS = ["reactor_5.S_O", "reactor_5.S_NH"]


class Identify(unittest.TestCase):
    def test_the_record_splits_at_day_28(self):
        rows = [[str(k / 96), "1", "2"] for k in range(56 * 96)]
        fit, val = bsm1_identify.split_series(rows, ["t", "a", "b"], ["x", "y"], 28.0)
        self.assertEqual((len(fit), len(val)), (28 * 96, 28 * 96))
        self.assertLess(float(fit[-1][0]), 28.0)
        self.assertEqual(float(val[0][0]), 28.0)
        with self.assertRaises(bsm1_identify.InputError):
            bsm1_identify.split_series(rows, ["t", "a", "b"], ["x"], 28.0)

    def test_logged_times_go_back_to_the_sample_grid(self):
        dt = 0.010416666666666666
        rows = bsm1_identify.exact_times([["28.01041667", "1"], ["0.01041666667", "2"]], dt)
        self.assertEqual(rows, [[repr(2689 * dt), "1"], [repr(dt), "2"]])
        self.assertLess(abs(float(rows[0][0]) - 2689 * dt), 1e-12)  # the log's text was 3e-9 off

    def test_first_evaluation_within_half_a_unit_of_the_decimal(self):
        h = [(50, 0.9), (100, 0.0123), (150, 0.01204), (200, 0.012)]
        self.assertEqual(bsm1_identify.evaluations_to_converge(h, 3), 100)  # 0.0003 <= 0.0005
        self.assertEqual(bsm1_identify.evaluations_to_converge(h, 4), 150)  # 0.00004 <= 0.00005, 0.0003 not

    def test_a_checkpoint_entry_gives_its_history_bit_for_bit(self):
        with tempfile.TemporaryDirectory() as d:
            e = Path(d) / "run-0-0.entry"
            rec = {"seed": 7, "result": {"history": [[50, (0.1).hex()], [100, "0x1.5p-10"]]}}
            e.write_text(json.dumps(rec) + "\n")
            self.assertEqual(bsm1_identify.entry_history(e), [(50, 0.1), (100, 1.3125 / 1024)])
            e.write_text("{}\n")
            with self.assertRaises(bsm1_identify.InputError):
                bsm1_identify.entry_history(e)

    def test_parameters_become_set_overrides(self):
        self.assertEqual(bsm1_identify.set_args({"plant.mu_H": 4.25}),
                         ["--set", "components.plant.params.mu_H=4.25"])


class Plots(unittest.TestCase):
    def run_folder(self, root, t_end):
        d = Path(root) / "run"
        d.mkdir()
        cfg = {"components": {"plant": {"type": "bsm1", "params": {"sensors": ", ".join(SENSORS)}}}}
        (d / "config.resolved.json").write_text(json.dumps(cfg))
        lines = ["t [d],plant.sensors[0] [g/m3],plant.sensors[1] [g/m3]"]
        lines += [f"{k / 96},{2 + k},{5 + k}" for k in range(t_end * 96 + 1)]
        (d / "timeseries.csv").write_text("\n".join(lines) + "\n")
        return d

    def data_file(self, root):
        p = Path(root) / "validation.csv"
        rows = ["# validation part", "t,reactor_5.S_NH,reactor_5.S_O"]
        rows += [f"{k / 96},{5 + k + 0.5},{2 + k - 0.25}" for k in range(96, 3 * 96)]
        p.write_text("\n".join(rows) + "\n")
        return p

    def test_fig5_pairs_data_and_run_at_the_data_times(self):
        with tempfile.TemporaryDirectory() as d:
            rows = bsm1_plots.fig5_rows(self.data_file(d), self.run_folder(d, 3), None)
            self.assertEqual(len(rows), 2 * 96)
            t, nh_true, nh_id, o_true, o_id = rows[0]
            self.assertEqual(t, 1.0)
            self.assertEqual((nh_true, nh_id), (5 + 96 + 0.5, 5 + 96))  # S_NH is sensors[1] of the run
            self.assertEqual((o_true, o_id), (2 + 96 - 0.25, 2 + 96))
            self.assertEqual(len(bsm1_plots.fig5_rows(self.data_file(d), Path(d) / "run", 0.5)), 49)

    def test_fig5_refuses_a_run_that_does_not_cover_the_data(self):
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaises(bsm1_plots.InputError) as e:
                bsm1_plots.fig5_rows(self.data_file(d), self.run_folder(d, 2), None)
            self.assertIn("no sample at t = 2.01", str(e.exception))

    def test_fig6_plots_one_line_per_swarm(self):
        with tempfile.TemporaryDirectory() as d:
            run = Path(d) / "cmp"
            run.mkdir()
            (run / "config.resolved.json").write_text("{}")
            (run / "swarms_cpso.csv").write_text("generation,swarm0,swarm1,swarm2,swarm3,swarm4\n0,1,1,1,1,1\n1,.5,.4,.3,.2,.1\n")
            r = subprocess.run([sys.executable, str(PLOTS), "fig6", "--compare", str(run), "--out", str(Path(d) / "o")],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            gp = (Path(d) / "o" / "fig6_swarms.gp").read_text()
            self.assertEqual(gp.count("using 1:"), 5)
            self.assertIn("title 'biomass_content'", gp)

    def test_not_a_run_is_refused_with_exit_2(self):
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run([sys.executable, str(PLOTS), "fig6", "--compare", d, "--out", str(Path(d) / "o")],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("swarms_cpso.csv: cannot be read", r.stderr)


class Recover(unittest.TestCase):
    def test_the_refinement_box_is_centred_at_the_best_point(self):
        # nlopt starts at its box's centre: the box must be centred at the swarm's best point,
        # 50 % of nominal wide each side, narrower only where a declared bound is nearer.
        nominal = {"plant.mu_H": 4.0, "plant.eta_g": 0.8, "plant.b_A": 0.05}
        box = bsm1_recover.refine_box({"plant.mu_H": 5.0, "plant.eta_g": 0.9, "plant.b_A": 0.02}, nominal)
        self.assertEqual(box["plant.mu_H"], [3.0, 7.0])
        lo, hi = box["plant.eta_g"]  # the cap eta_g <= 1 is 0.1 away
        self.assertAlmostEqual(lo, 0.8)
        self.assertAlmostEqual(hi, 1.0)
        lo, hi = box["plant.b_A"]  # 0.2 x nominal = 0.01 is 0.01 away
        self.assertAlmostEqual(lo, 0.01)
        self.assertAlmostEqual(hi, 0.03)

    def test_a_best_point_at_a_cap_gets_a_thin_box_inside_it(self):
        lo, hi = bsm1_recover.refine_box({"plant.eta_h": 1.0}, {"plant.eta_h": 0.8})["plant.eta_h"]
        self.assertLess(lo, hi)
        self.assertEqual(hi, 1.0)


if __name__ == "__main__":
    unittest.main()
