"""cicada export-fmu (issue 24 item 2), through the CLI and, for the FMU binary alone, ctypes.

The round trip: configs/export_fmu_pid_lag1.json is tuned; its tuned controller is exported with
--from the run folder; the FMU, imported back by the `fmu` component in place of the native pid
in the same closed loop (tuned.json with only the controller's type changed), logs the same
signals bit for bit (timeseries.csv byte-identical, the same fitness). The exported FMU is read
back by core/fmi (`cicada describe x.fmu`), and its binary is driven call by call through ctypes
as any FMI 2.0 importer would. Bad input: an unknown component (did you mean), a component with a
file parameter, --out into a missing folder, a continuous component: exit 2, nothing written.
Environment: CICADA_CLI (the cicada binary), CICADA_SOURCE_DIR.
"""
import ctypes
import json
import os
import shutil
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET
import zipfile

CLI = os.environ["CICADA_CLI"]
SOURCE = os.environ["CICADA_SOURCE_DIR"]
CONFIG = os.path.join(SOURCE, "configs/export_fmu_pid_lag1.json")


def cicada(args, cwd=None, env=None):
    return subprocess.run([CLI] + args, cwd=cwd, capture_output=True, text=True, env=env)


def run(args, cwd=None, env=None):
    p = cicada(args, cwd, env)
    if p.returncode != 0:
        raise AssertionError(f"cicada {' '.join(args)} exited {p.returncode}: {p.stdout}{p.stderr}")
    return p


def load(path):
    with open(path) as f:
        return json.load(f)


def read(path):
    with open(path) as f:
        return f.read()


def model_description(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def variables(root):
    return {v.get("name"): v for v in root.find("ModelVariables")}


class Fixture:
    """One tune and one export, shared by the tests (a tune takes a fraction of a second)."""
    tmp = None

    @classmethod
    def get(cls):
        if cls.tmp is None:
            cls.tmp = tempfile.mkdtemp(prefix="export-fmu-")
            cls.env = dict(os.environ, XDG_CACHE_HOME=os.path.join(cls.tmp, "cache"))
            cls.tune = os.path.join(cls.tmp, "tune")
            run(["run", CONFIG, "--out", cls.tune, "--quiet"], env=cls.env)
            cls.fmu = os.path.join(cls.tmp, "pid.fmu")
            cls.said = run(["export-fmu", CONFIG, "controller", "--from", cls.tune, "--out", cls.fmu], env=cls.env).stderr
        return cls


class RoundTrip(unittest.TestCase):
    def setUp(self):
        self.f = Fixture.get()

    def test_the_exported_controller_flies_the_native_loop_bit_for_bit(self):
        f = self.f
        tuned = load(os.path.join(f.tune, "tuned.json"))
        native = os.path.join(f.tmp, "native")
        run(["run", os.path.join(f.tune, "tuned.json"), "--out", native, "--quiet"], env=f.env)
        tuned["components"]["controller"] = {"type": "fmu", "params": {"file": f.fmu, "interface": "co_simulation"}}
        tuned["name"] = "export_fmu_round_trip"
        path = os.path.join(f.tmp, "with_fmu.json")
        with open(path, "w") as out:
            json.dump(tuned, out)
        flown = os.path.join(f.tmp, "flown")
        run(["run", path, "--out", flown, "--quiet"], env=f.env)
        a, b = read(os.path.join(native, "timeseries.csv")), read(os.path.join(flown, "timeseries.csv"))
        self.assertGreater(len(a.splitlines()), 100)
        self.assertEqual(a, b)  # every logged signal, every step, bit for bit
        self.assertEqual(load(os.path.join(flown, "metrics.json"))["fitness"],
                         load(os.path.join(native, "metrics.json"))["fitness"])
        # and the tuned controller is not the config's: the start values matter
        self.assertNotEqual(load(os.path.join(f.tune, "metrics.json"))["best_fitness"],
                            load(os.path.join(f.tune, "metrics.json"))["start_fitness"])

    def test_the_model_description_carries_ports_units_parameters_and_the_step(self):
        f = self.f
        root = model_description(f.fmu)
        self.assertEqual(root.get("fmiVersion"), "2.0")
        cs = root.find("CoSimulation")
        self.assertEqual(cs.get("modelIdentifier"), "controller")
        self.assertIsNone(root.find("ModelExchange"))
        self.assertEqual(float(root.find("DefaultExperiment").get("stepSize")), 0.2)  # the pid's dt
        v = variables(root)
        self.assertEqual([n for n, x in v.items() if x.get("causality") == "input"], ["r", "y"])
        self.assertEqual([n for n, x in v.items() if x.get("causality") == "output"], ["u"])
        best = load(os.path.join(f.tune, "metrics.json"))["best_parameters_flat"]
        for name in ("kp", "ki", "kd", "n"):
            real = v[name].find("Real")
            self.assertEqual(float(real.get("start")), best["controller." + name], name)  # exactly
            self.assertEqual(v[name].get("causality"), "parameter")
        self.assertEqual(v["ki"].find("Real").get("unit"), "1/s")
        self.assertEqual(float(v["kp"].find("Real").get("max")), 1000.0)
        self.assertEqual(float(v["u_max"].find("Real").get("start")), 3.0)
        self.assertNotIn("dt", v)  # the sample time is the FMU's step, fixed at export
        units = [u.get("name") for u in root.find("UnitDefinitions")]
        self.assertIn("1/s", units)
        out = root.find("ModelStructure").find("Outputs")[0]
        self.assertEqual(out.get("index"), "3")
        self.assertEqual(out.get("dependencies"), "1 2")  # u reads r and y directly
        with zipfile.ZipFile(f.fmu) as z:
            names = set(z.namelist())
        self.assertTrue({"binaries/linux64/controller.so", "resources/cicada_pid.so",
                         "resources/cicada_component.json"} <= names, names)
        self.assertIn("start values from", f.said)

    def test_each_export_has_a_fresh_guid_and_metrics_json_gives_the_same_starts(self):
        f = self.f
        only_metrics = os.path.join(f.tmp, "only_metrics")
        shutil.copytree(f.tune, only_metrics)
        os.remove(os.path.join(only_metrics, "tuned.json"))
        again = os.path.join(f.tmp, "again.fmu")
        p = run(["export-fmu", CONFIG, "controller", "--from", only_metrics, "--out", again], env=f.env)
        self.assertIn("metrics.json", p.stderr)
        a, b = model_description(f.fmu), model_description(again)
        self.assertNotEqual(a.get("guid"), b.get("guid"))
        va, vb = variables(a), variables(b)
        for name in ("kp", "ki", "kd", "n"):
            self.assertEqual(va[name].find("Real").get("start"), vb[name].find("Real").get("start"))

    def test_core_fmi_reads_the_fmu_back(self):
        f = self.f
        d = json.loads(run(["describe", f.fmu], env=f.env).stdout)
        self.assertEqual(d["fmu"]["interface"], "co_simulation")
        self.assertEqual([p["name"] for p in d["inputs"]], ["r", "y"])
        self.assertEqual([p["name"] for p in d["outputs"]], ["u"])
        self.assertEqual(sorted(d["outputs"][0]["depends_on"]), ["r", "y"])
        self.assertAlmostEqual(d["sample_time"], 0.2, places=15)
        kp = next(p for p in d["parameters"] if p["name"] == "kp")
        self.assertEqual(kp["max"], 1000.0)


@unittest.skipIf(os.environ.get("CICADA_SANITIZED") == "1",
                 "the sanitized FMU binary needs the sanitizer runtime, which this interpreter lacks")
class Fmi2Binary(unittest.TestCase):
    """The binary driven as any FMI 2.0 importer would, through ctypes."""

    def setUp(self):
        f = Fixture.get()
        self.dir = tempfile.mkdtemp(prefix="fmu-unpacked-", dir=f.tmp)
        with zipfile.ZipFile(f.fmu) as z:
            z.extractall(self.dir)
        root = model_description(f.fmu)
        self.guid = root.get("guid").encode()
        self.vr = {n: int(v.get("valueReference")) for n, v in variables(root).items()}
        self.lib = ctypes.CDLL(os.path.join(self.dir, "binaries/linux64/controller.so"))
        self.messages = []
        LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                  ctypes.c_char_p)

        def log(env, name, status, category, fmt, text):  # the shim always passes "%s", text
            self.messages.append(text.decode())
        self.logger = LOGGER(log)

        class Callbacks(ctypes.Structure):
            _fields_ = [("logger", LOGGER), ("allocate", ctypes.c_void_p), ("free", ctypes.c_void_p),
                        ("step_finished", ctypes.c_void_p), ("env", ctypes.c_void_p)]
        self.callbacks = Callbacks(self.logger, None, None, None, None)
        self.lib.fmi2Instantiate.restype = ctypes.c_void_p
        self.lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                             ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
        for fn in ("fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2DoStep",
                   "fmi2GetReal", "fmi2SetReal", "fmi2Reset", "fmi2Terminate", "fmi2GetFMUstate", "fmi2GetInteger"):
            getattr(self.lib, fn).restype = ctypes.c_int
        self.lib.fmi2SetupExperiment.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                                                 ctypes.c_int, ctypes.c_double]
        self.lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        self.lib.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
        for fn in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Reset", "fmi2Terminate"):
            getattr(self.lib, fn).argtypes = [ctypes.c_void_p]
        self.uri = ("file://" + os.path.join(self.dir, "resources").replace(" ", "%20") + "/").encode()

    def instantiate(self, guid=None, kind=1):
        return self.lib.fmi2Instantiate(b"pid", kind, guid or self.guid, self.uri, ctypes.byref(self.callbacks), 0, 0)

    def set(self, c, name, value):
        return self.lib.fmi2SetReal(ctypes.c_void_p(c), (ctypes.c_uint * 1)(self.vr[name]), 1, (ctypes.c_double * 1)(value))

    def get(self, c, name):
        out = (ctypes.c_double * 1)()
        status = self.lib.fmi2GetReal(ctypes.c_void_p(c), (ctypes.c_uint * 1)(self.vr[name]), 1, out)
        self.assertEqual(status, 0, self.messages)
        return out[0]

    def start(self, c, kp=None):
        self.assertEqual(self.lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0)
        self.assertEqual(self.lib.fmi2EnterInitializationMode(c), 0)
        if kp is not None:
            self.assertEqual(self.set(c, "kp", kp), 0)
        self.assertEqual(self.lib.fmi2ExitInitializationMode(c), 0, self.messages)

    def fly(self, c, steps, h=0.2):
        ys, t = [], 0.0
        for k in range(steps):
            self.set(c, "r", 1.0)
            self.set(c, "y", 0.1 * k)
            ys.append(self.get(c, "u"))
            self.assertEqual(self.lib.fmi2DoStep(c, t, h, 1), 0, self.messages)
            t += h
        return ys

    def test_every_function_the_standard_requires_is_exported(self):
        for fn in ("GetTypesPlatform GetVersion SetDebugLogging Instantiate FreeInstance SetupExperiment "
                   "EnterInitializationMode ExitInitializationMode Terminate Reset GetReal GetInteger GetBoolean "
                   "GetString SetReal SetInteger SetBoolean SetString GetFMUstate SetFMUstate FreeFMUstate "
                   "SerializedFMUstateSize SerializeFMUstate DeSerializeFMUstate GetDirectionalDerivative "
                   "SetRealInputDerivatives GetRealOutputDerivatives DoStep CancelStep GetStatus GetRealStatus "
                   "GetIntegerStatus GetBooleanStatus GetStringStatus").split():
            self.assertTrue(hasattr(self.lib, "fmi2" + fn), fn)
        self.lib.fmi2GetVersion.restype = ctypes.c_char_p
        self.lib.fmi2GetTypesPlatform.restype = ctypes.c_char_p
        self.assertEqual(self.lib.fmi2GetVersion(), b"2.0")
        self.assertEqual(self.lib.fmi2GetTypesPlatform(), b"default")

    def test_a_wrong_guid_and_model_exchange_are_refused_with_a_message(self):
        self.assertIsNone(self.instantiate(b"{not-this-one}"))
        self.assertIn("wrong GUID", self.messages[-1])
        self.assertIsNone(self.instantiate(kind=0))
        self.assertIn("co-simulation only", self.messages[-1])

    def test_reset_repeats_a_run_and_a_parameter_changes_it(self):
        c = self.instantiate()
        self.assertIsNotNone(c, self.messages)
        self.start(c)
        first = self.fly(c, 10)
        self.assertEqual(self.lib.fmi2Reset(c), 0)
        self.start(c)
        self.assertEqual(self.fly(c, 10), first)
        self.assertEqual(self.lib.fmi2Reset(c), 0)
        self.start(c, kp=0.0)
        self.assertNotEqual(self.fly(c, 10), first)
        self.lib.fmi2FreeInstance(c)

    def test_a_step_of_two_sample_times_is_two_steps(self):
        one, two = self.instantiate(), self.instantiate()
        self.start(one), self.start(two)
        for c in (one, two):
            self.set(c, "r", 1.0), self.set(c, "y", 0.25)
        for k in range(2):
            self.assertEqual(self.lib.fmi2DoStep(one, 0.2 * k, 0.2, 1), 0)
        self.assertEqual(self.lib.fmi2DoStep(two, 0.0, 0.4, 1), 0, self.messages)
        self.assertEqual(self.get(one, "u"), self.get(two, "u"))
        self.lib.fmi2FreeInstance(one), self.lib.fmi2FreeInstance(two)

    def test_refusals_return_error_with_a_message(self):
        c = self.instantiate()
        self.lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
        self.lib.fmi2EnterInitializationMode(c)
        self.assertEqual(self.set(c, "kp", 2000.0), 3)  # fmi2Error: above kp's max
        self.assertIn("kp = 2000 is outside [0, 1000]", self.messages[-1])
        self.assertEqual(self.lib.fmi2ExitInitializationMode(c), 0)
        self.assertEqual(self.set(c, "kp", 1.0), 3)
        self.assertIn("fixed", self.messages[-1])
        self.assertEqual(self.lib.fmi2DoStep(c, 0.0, 0.3, 1), 3)
        self.assertIn("not a whole number of the component's sample time 0.2", self.messages[-1])
        self.assertEqual(self.lib.fmi2GetFMUstate(ctypes.c_void_p(c), ctypes.byref(ctypes.c_void_p())), 3)
        self.assertIn("fmi2GetFMUstate is not supported", self.messages[-1])
        self.assertEqual(self.lib.fmi2GetInteger(ctypes.c_void_p(c), (ctypes.c_uint * 1)(self.vr["kp"]), 1,
                                                 (ctypes.c_int * 1)()), 3)
        self.assertIn("is the Real kp, not a Integer", self.messages[-1])
        self.lib.fmi2FreeInstance(c)


class BadInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def refused(self, args, *words):
        out = os.path.join(self.dir, "x.fmu")
        p = cicada(["export-fmu"] + args + ["--out", out] if "--out" not in args else ["export-fmu"] + args)
        self.assertEqual(p.returncode, 2, p.stderr)
        for w in words:
            self.assertIn(w, p.stderr)
        self.assertEqual([n for n in os.listdir(self.dir) if n != "ref.csv" and not n.endswith(".json")], [])
        return p

    def test_an_unknown_component_says_did_you_mean(self):
        self.refused([CONFIG, "controler"], "no component 'controler'", "did you mean 'controller'")

    def test_a_file_parameter_is_refused_by_name(self):
        with open(os.path.join(self.dir, "ref.csv"), "w") as f:
            f.write("t,r\n0,0\n5,1\n")
        cfg = load(CONFIG)
        cfg["components"]["reference"] = {"type": "table_source", "params": {"file": os.path.join(self.dir, "ref.csv"),
                                                                                  "columns": "r"}}
        cfg["connections"][0] = "reference.y -> controller.r"
        cfg["simulation"]["log"] = ["reference.y"]
        cfg["task"] = {"kind": "simulate"}
        path = os.path.join(self.dir, "table.json")
        with open(path, "w") as f:
            json.dump(cfg, f)
        self.refused([path, "reference"], "component 'reference' (table_source): parameter 'file'", "cannot carry it")

    def test_out_into_a_missing_folder_and_a_continuous_component(self):
        missing = os.path.join(self.dir, "nowhere", "x.fmu")
        self.refused([CONFIG, "controller", "--out", missing], "--out " + missing, "does not exist")
        self.refused([CONFIG, "plant"], "component 'plant' (lag1) is continuous")

    def test_a_failed_export_leaves_an_earlier_file_untouched(self):
        out = os.path.join(self.dir, "x.fmu")
        with open(out, "w") as f:
            f.write("earlier")
        p = cicada(["export-fmu", CONFIG, "plant", "--out", out])
        self.assertEqual(p.returncode, 2)
        self.assertEqual(read(out), "earlier")
        self.assertEqual(os.listdir(self.dir), ["x.fmu"])  # no temporary file left either

    def test_from_a_folder_without_tuned_parameters(self):
        self.refused([CONFIG, "controller", "--from", self.dir], "neither tuned.json nor metrics.json")


def tearDownModule():
    if Fixture.tmp:
        shutil.rmtree(Fixture.tmp, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
