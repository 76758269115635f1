// Loop kernels (loop_kernel.hpp): the major-step loop generated for one graph and compiled. A
// kernel must do what the generic loop does, bit for bit: the tracking sums, the outcome (reason,
// time, component, message), over every kind of call (output, step, update, advance), in-place
// and copied inputs, divergence and failures. And it is refused where it does not apply.
#include <cstdlib>
#include <cstring>

#include <doctest/doctest.h>

#include "cicada/runtime/loop_kernel.hpp"
#include "cicada/runtime/metrics.hpp"
#include "cicada/runtime/optimizer_driver.hpp"
#include "support.hpp"

using namespace test;

namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A closed loop: sine reference, PID (sample time pid_dt), the given plant; extra components and
// connections appended.
std::string Loop(const std::string& plant, const std::string& plant_params, const std::string& simulation,
                 const std::string& extra_components = "", const std::string& extra_connections = "") {
  return "{\"components\": {\"ref\": {\"type\": \"sine\", \"params\": {\"period\": 40}},"
         " \"pid\": {\"type\": \"pid\", \"params\": {\"kp\": 0.5, \"ki\": 0.2, \"kd\": 0.1, \"n\": 1, \"dt\": 1, \"u_min\": -5, \"u_max\": 5}},"
         " \"plant\": {\"type\": \"" + plant + "\", \"params\": {" + plant_params + "}}" + extra_components + "},"
         " \"connections\": [\"ref.r -> pid.r\", \"plant.y -> pid.y\", \"pid.u -> plant.u\"" + extra_connections + "],"
         " \"simulation\": " + simulation + "}";
}
const std::string kEveryStep = "{\"t_end\": 500, \"dt\": 1}";

std::shared_ptr<const LoopKernel> KernelFor(GraphInstance& g, const StepObserver::ScalarTracking* fused) {
  const LoopKernelSpec spec = g.LoopKernelFor(fused);
  REQUIRE_MESSAGE(!spec.source.empty(), spec.why);
  return LoopKernel::Compile(spec, TempDir("kernels"));
}

// The config run by the generic loop and by its kernel, with the tracking pair ref -> out fused,
// then both again without an observer: the same sums and outcomes, bit for bit. Returns the
// generic loop's outcome.
Outcome CheckKernelMatchesGeneric(const std::string& cfg, const std::string& ref, const std::string& out,
                                  Outcome::Reason expected) {
  Compiled c = Compile(cfg);
  TrackingPair p;
  p.reference = ref;
  p.output = out;
  p.ref_offset = c.plan.signals.at(ref).offset;
  p.out_offset = c.plan.signals.at(out).offset;
  GraphInstance generic(c.plan), compiled(c.plan);
  TrackingMetrics a(p), b(p);
  StepObserver::ScalarTracking fused;
  REQUIRE(b.FusedScalarTracking(&fused));
  compiled.UseLoopKernel(KernelFor(compiled, &fused));
  Outcome first;
  for (int pass = 0; pass < 2; ++pass) {  // the second pass reuses both instances
    CAPTURE(pass);
    const Outcome x = generic.Run(&a), y = compiled.Run(&b);
    first = x;
    CHECK(x.reason == expected);
    CHECK(x.reason == y.reason);
    CHECK(SameBits(x.t_reached, y.t_reached));
    CHECK(x.component == y.component);
    CHECK(x.message == y.message);
    CHECK(a.samples() == b.samples());
    for (const std::string& m : TrackingMetrics::MetricNames()) {
      CAPTURE(m);
      CHECK(SameBits(a.Scalar(m), b.Scalar(m)));
    }
    const Outcome bx = generic.Run(nullptr), by = compiled.Run(nullptr);
    CHECK(bx.reason == by.reason);
    CHECK(SameBits(bx.t_reached, by.t_reached));
    CHECK(bx.message == by.message);
    a = TrackingMetrics(p), b = TrackingMetrics(p);
  }
  CHECK(a.samples() == 0);
  return first;
}

}  // namespace

TEST_CASE("loop kernel: the quick-start loop gives the generic loop's sums and outcome, bit for bit") {
  CheckKernelMatchesGeneric(Loop("narx", "", "{\"t_end\": 2000, \"dt\": 1}"), "ref.r", "plant.y", Outcome::Completed);
}

TEST_CASE("loop kernel: every kind of call gives the generic loop's numbers") {
  SUBCASE("a plant advanced in one call (ABI 1.2), followers reading its output") {
    CheckKernelMatchesGeneric(Loop("test_lag", "\"a\": 0.8", kEveryStep,
                                   ", \"f\": {\"type\": \"test_lag\", \"params\": {\"a\": 0.3}}"
                                   ", \"z\": {\"type\": \"test_lag\", \"params\": {\"a\": 0.6}}",
                                   ", \"plant.y -> f.u\", \"plant.y -> z.u\""),
                              "ref.r", "plant.y", Outcome::Completed);
  }
  SUBCASE("update + output (ABI 1.1 tables)") {
    CheckKernelMatchesGeneric(Loop("test_lag_v11", "\"a\": 0.8", kEveryStep), "ref.r", "plant.y", Outcome::Completed);
  }
  SUBCASE("inputs read in place: pid.r and pid.y adjacent in the signal vector") {
    CheckKernelMatchesGeneric(
        "{\"components\": {\"a\": {\"type\": \"sine\", \"params\": {\"period\": 40}},"
        " \"pid\": {\"type\": \"pid\", \"params\": {\"kp\": 0.5, \"ki\": 0.2, \"kd\": 0.1, \"n\": 1, \"dt\": 0.5}},"
        " \"plant\": {\"type\": \"narx\", \"params\": {\"dt\": 0.5}}},"
        " \"connections\": [\"a.r -> pid.r\", \"a.rd -> pid.y\", \"pid.u -> plant.u\"],"
        " \"simulation\": {\"t_end\": 100, \"dt\": 0.5}}",
        "a.r", "plant.y", Outcome::Completed);
  }
}

TEST_CASE("loop kernel: divergence and failures are reported as the generic loop reports them") {
  auto faulty = [](const std::string& mode) {
    return "{\"components\": {\"s\": {\"type\": \"step\", \"params\": {\"initial\": 1, \"final\": 2, \"t_step\": 0.2}},"
           " \"f\": {\"type\": \"test_faulty\", \"params\": {\"mode\": \"" + mode + "\", \"at\": 0.5}},"
           " \"g\": {\"type\": \"test_gain\", \"params\": {\"k\": 2}}},"
           " \"connections\": [\"f.y -> g.u\"], \"simulation\": {\"t_end\": 1, \"dt\": 0.1}}";
  };
  SUBCASE("a non-finite output") { CheckKernelMatchesGeneric(faulty("nan"), "s.r", "f.y", Outcome::Diverged); }
  SUBCASE("an output leaving its safe range") { CheckKernelMatchesGeneric(faulty("range"), "s.r", "f.y", Outcome::Diverged); }
  SUBCASE("a block that throws") { CheckKernelMatchesGeneric(faulty("error"), "s.r", "f.y", Outcome::Failed); }
  SUBCASE("a plant that leaves its safe range") {
    CheckKernelMatchesGeneric(Loop("test_lag", "\"a\": 3, \"y0\": 1", kEveryStep), "ref.r", "plant.y", Outcome::Diverged);
  }
  SUBCASE("an advance that fails") {
    const Outcome o = CheckKernelMatchesGeneric(Loop("test_lag", "\"a\": 0.8, \"fail_at\": 17", kEveryStep), "ref.r",
                                                "plant.y", Outcome::Failed);
    CHECK(o.message == "component 'plant' at t = 17: lag refuses to update");
  }
  // The producer of a NaN is named, with its port, though a block earlier in the config reads it.
  SUBCASE("a NaN from a block evaluated first but listed last") {
    const Outcome o = CheckKernelMatchesGeneric(
        "{\"components\": {\"s\": {\"type\": \"step\"}, \"g\": {\"type\": \"test_gain\", \"params\": {\"k\": 2}},"
        " \"p\": {\"type\": \"test_nan_plant\", \"params\": {\"fault\": \"output\", \"at\": 0.5}}},"
        " \"connections\": [\"p.b -> g.u\", \"g.y -> p.u\"], \"simulation\": {\"t_end\": 1, \"dt\": 0.1}}",
        "s.r", "g.y", Outcome::Diverged);
    CHECK(o.component == "p");
    CHECK_MESSAGE(o.message.find("non-finite output p.b = nan") != std::string::npos, o.message);
  }
  SUBCASE("a NaN from an advanced plant, read by the PID before it") {
    const Outcome o = CheckKernelMatchesGeneric(Loop("test_lag", "\"a\": 0.8, \"nan_at\": 17", kEveryStep), "ref.r",
                                                "plant.y", Outcome::Diverged);
    CHECK(o.component == "plant");
    CHECK(o.t_reached == 17);
  }
}

// The kernel writes the first step (k = 0, no tracking sums), the steps in between and the last
// (k = steps: output instead of step, nothing after the sums) out apart: each of them, and runs
// of one and two steps, must still be the generic loop's.
TEST_CASE("loop kernel: the first and the last step, and runs of one and two steps, are the generic loop's") {
  auto faulty = [](const std::string& mode, const std::string& at) {
    return "{\"components\": {\"s\": {\"type\": \"step\", \"params\": {\"initial\": 1, \"final\": 2, \"t_step\": 0.2}},"
           " \"f\": {\"type\": \"test_faulty\", \"params\": {\"mode\": \"" + mode + "\", \"at\": " + at + "}},"
           " \"g\": {\"type\": \"test_gain\", \"params\": {\"k\": 2}}},"
           " \"connections\": [\"f.y -> g.u\"], \"simulation\": {\"t_end\": 1, \"dt\": 0.1}}";
  };
  SUBCASE("one step") { CheckKernelMatchesGeneric(Loop("narx", "", "{\"t_end\": 1, \"dt\": 1}"), "ref.r", "plant.y", Outcome::Completed); }
  SUBCASE("two steps") { CheckKernelMatchesGeneric(Loop("narx", "", "{\"t_end\": 2, \"dt\": 1}"), "ref.r", "plant.y", Outcome::Completed); }
  SUBCASE("a NaN at the first step") {
    const Outcome o = CheckKernelMatchesGeneric(faulty("nan", "0"), "s.r", "f.y", Outcome::Diverged);
    CHECK(o.t_reached == 0);
  }
  SUBCASE("a failure at the first step") { CheckKernelMatchesGeneric(faulty("error", "0"), "s.r", "f.y", Outcome::Failed); }
  SUBCASE("a NaN at the last step") {
    const Outcome o = CheckKernelMatchesGeneric(faulty("nan", "0.95"), "s.r", "f.y", Outcome::Diverged);
    CHECK(o.t_reached == 1);
  }
  SUBCASE("a failure at the last step") {
    const Outcome o = CheckKernelMatchesGeneric(faulty("error", "0.95"), "s.r", "f.y", Outcome::Failed);
    CHECK(o.t_reached == 1);
  }
  // Six signals no safe range covers (the sine's four, then p.a and p.b): a NaN in the sixth must
  // be seen by the finiteness sum, which the generic loop takes six wide here.
  SUBCASE("a NaN in the sixth signal without a safe range") {
    const Outcome o = CheckKernelMatchesGeneric(
        "{\"components\": {\"a\": {\"type\": \"sine\", \"params\": {\"period\": 40}},"
        " \"p\": {\"type\": \"test_nan_plant\", \"params\": {\"fault\": \"output\", \"port\": \"b\", \"at\": 0.5}}},"
        " \"connections\": [\"a.r -> p.u\"], \"simulation\": {\"t_end\": 1, \"dt\": 0.1}}",
        "a.r", "p.a", Outcome::Diverged);
    CHECK(o.component == "p");
    CHECK_MESSAGE(o.message.find("non-finite output p.b = nan") != std::string::npos, o.message);
  }
  SUBCASE("an advanced plant whose first output is NaN") {
    const Outcome o = CheckKernelMatchesGeneric(Loop("test_lag", "\"a\": 0.8, \"nan_at\": 0", kEveryStep), "ref.r",
                                                "plant.y", Outcome::Diverged);
    CHECK(o.t_reached == 0);
  }
  SUBCASE("an advanced plant whose output turns NaN at the last step") {
    const Outcome o = CheckKernelMatchesGeneric(Loop("test_lag", "\"a\": 0.8, \"nan_at\": 500", kEveryStep), "ref.r",
                                                "plant.y", Outcome::Diverged);
    CHECK(o.t_reached == 500);
  }
}

TEST_CASE("loop kernel: refused for another graph, and where it does not apply") {
  Compiled a = Compile(Loop("narx", "", kEveryStep));
  Compiled b = Compile(Loop("narx", "", kEveryStep, ", \"f\": {\"type\": \"test_lag\", \"params\": {\"a\": 0.3}}",
                            ", \"plant.y -> f.u\""));  // one block more
  GraphInstance ga(a.plan), gb(b.plan);
  auto kernel = KernelFor(ga, nullptr);
  try {
    gb.UseLoopKernel(kernel);
    FAIL("a kernel of another graph was accepted");
  } catch (const RunError& e) {
    CHECK(std::string(e.what()).find("generated for another graph") != std::string::npos);
  }
  // The kernel made without a tracking pair serves observer-less runs; a run with an observer
  // takes the generic loop, and gets its sums.
  ga.UseLoopKernel(kernel);
  CHECK(ga.Run(nullptr).reason == Outcome::Completed);
  TrackingPair p;
  p.ref_offset = a.plan.signals.at("ref.r").offset;
  p.out_offset = a.plan.signals.at("plant.y").offset;
  TrackingMetrics m(p);
  CHECK(ga.Run(&m).reason == Outcome::Completed);
  CHECK(m.samples() == 500);

  SUBCASE("continuous states") {
    Compiled c = Compile(Loop("lag1", "\"tau\": 3", kEveryStep));
    GraphInstance g(c.plan);
    const LoopKernelSpec spec = g.LoopKernelFor();
    CHECK(spec.source.empty());
    CHECK(spec.why.find("continuous states") != std::string::npos);
    CHECK_THROWS_WITH_AS(LoopKernel::Compile(spec, TempDir("none")), doctest::Contains("continuous states"), RunError);
  }
  SUBCASE("a block slower than the major step") {
    Compiled c = Compile(Loop("narx", "", "{\"t_end\": 100, \"dt\": 0.5}"));
    GraphInstance g(c.plan);
    const LoopKernelSpec spec = g.LoopKernelFor();
    CHECK(spec.source.empty());
    CHECK_MESSAGE(spec.why.find("component 'plant' samples slower") != std::string::npos, spec.why);
  }
}

TEST_CASE("loop kernel: a compiler that fails is reported with its output, and nothing is left behind") {
  Compiled c = Compile(Loop("narx", "", kEveryStep));
  GraphInstance g(c.plan);
  const std::string dir = TempDir("broken");
  ::setenv("CICADA_CXX", "echo the compiler is broken >&2; false", 1);
  std::string error;
  try {
    LoopKernel::Compile(g.LoopKernelFor(), dir);
  } catch (const RunError& e) {
    error = e.what();
  }
  CHECK(error.find("the compiler failed") != std::string::npos);
  CHECK(error.find("the compiler is broken") != std::string::npos);
  ::unsetenv("CICADA_CXX");
  const LoopKernelSpec spec = g.LoopKernelFor();
  CHECK(std::system(("ls '" + dir + "'/*.so > /dev/null 2>&1").c_str()) != 0);  // no library, not even a partial one
  // With a working compiler, the same folder then gets the library.
  auto k = LoopKernel::Compile(spec, dir);
  CHECK(Exists(k->path()));
}

namespace {

// The committed config run twice, with the generic loop and with simulation.loop = "kernel"
// (kernels compiled into a fresh folder): the two metrics.json.
std::pair<Json, Json> RunBothLoops(const std::string& config, RunOptions ro, const std::string& tag) {
  ::setenv("CICADA_KERNEL_DIR", TempDir(tag + "-kernels").c_str(), 1);
  ro.quiet = true;
  const std::string path = std::string(CICADA_SOURCE_DIR) + "/configs/" + config;
  Experiment generic = LoadExperiment(path, ro, Registry());
  ro.overrides.push_back("simulation.loop=kernel");
  Experiment kernel = LoadExperiment(path, ro, Registry());
  std::pair<Json, Json> m = {RunExperiment(generic, TempDir(tag + "-generic"), ro),
                             RunExperiment(kernel, TempDir(tag + "-kernel"), ro)};
  ::unsetenv("CICADA_KERNEL_DIR");
  return m;
}

}  // namespace

TEST_CASE("simulation.loop: a tuning run on its loop kernel finds the generic loop's best, bit for bit") {
  RunOptions ro;
  ro.threads = 2;
  ro.overrides = {"task.optimizer.params.generations=10", "task.max_evaluations=300"};
  const auto [mg, mk] = RunBothLoops("quickstart_narx_pid_pso.json", ro, "tune");
  CHECK(mg["loop"] == "generic");
  CHECK(mk["loop"] == "kernel");
  CHECK(mk["evaluations"] == 300);
  CHECK(mk["loop_kernel"] == "loop_kernel.cpp");
  CHECK_FALSE(mg.contains("loop_kernel"));
  CHECK(SameBits(mg["best_fitness"].get<double>(), mk["best_fitness"].get<double>()));
  CHECK(mg["best_parameters_flat"] == mk["best_parameters_flat"]);
}

TEST_CASE("simulation.loop: a compare run tunes every method on its loop kernel, with the generic loop's results") {
  RunOptions ro;
  ro.overrides = {"task.runs=2", "task.max_evaluations=60"};
  const auto [mg, mk] = RunBothLoops("compare_narx_pid_pso_vs_nlopt.json", ro, "compare");
  REQUIRE(mg["methods"].size() == 3);
  REQUIRE(mk["methods"].size() == 3);
  for (size_t k = 0; k < 3; ++k) {
    CAPTURE(k);
    CHECK(mg["methods"][k]["loop"] == "generic");
    CHECK(mk["methods"][k]["loop"] == "kernel");
    CHECK(mk["methods"][k]["loop_kernel"] == "loop_kernel_" + std::to_string(k + 1) + ".cpp");
    REQUIRE(mk["methods"][k]["runs"].size() == 2);
    for (size_t r = 0; r < 2; ++r)
      CHECK(SameBits(mg["methods"][k]["runs"][r]["best_fitness"].get<double>(),
                     mk["methods"][k]["runs"][r]["best_fitness"].get<double>()));
  }
}

TEST_CASE("simulation.loop: an unknown value is refused with the nearest known one, \"kernel\" where none applies fails") {
  CHECK(CompileError(Loop("narx", "", "{\"t_end\": 10, \"dt\": 1, \"loop\": \"kernal\"}"))
            .find("simulation.loop must be \"generic\", \"kernel\" or \"auto\" (did you mean 'kernel'?)") != std::string::npos);
  // A graph with continuous states: "kernel" is an error naming why, "auto" falls back.
  const std::string dir = TempDir("loop-cli");
  const std::string cfg = dir + "/lag1.json";
  WriteFile(cfg, "{\"components\": {\"ref\": {\"type\": \"sine\", \"params\": {\"period\": 40}},"
                 " \"pid\": {\"type\": \"pid\", \"params\": {\"kp\": 0.5, \"ki\": 0.2, \"kd\": 0, \"n\": 1, \"dt\": 1}},"
                 " \"plant\": {\"type\": \"lag1\", \"params\": {\"tau\": 3}}},"
                 " \"connections\": [\"ref.r -> pid.r\", \"plant.y -> pid.y\", \"pid.u -> plant.u\"],"
                 " \"simulation\": {\"t_end\": 20, \"dt\": 1},"
                 " \"task\": {\"kind\": \"tune\", \"objective\": {\"metric\": \"sae\", \"reference\": \"ref.r\", \"output\": \"plant.y\"},"
                 " \"optimizer\": {\"type\": \"pso\", \"params\": {\"swarm_size\": 4, \"generations\": 2}}, \"max_evaluations\": 8}}");
  CommandResult hard = Cli("run '" + cfg + "' --out '" + dir + "/hard' --set simulation.loop=kernel");
  CHECK(hard.status != 0);
  CHECK(hard.output.find("simulation.loop = \"kernel\": the graph has continuous states") != std::string::npos);
  CHECK_FALSE(Exists(dir + "/hard"));
  CommandResult soft = Cli("run '" + cfg + "' --out '" + dir + "/soft' --set simulation.loop=auto");
  CHECK(soft.status == 0);
  CHECK(soft.output.find("generic loop (no loop kernel: the graph has continuous states") != std::string::npos);
  CHECK(Exists(dir + "/soft/metrics.json"));
}
