// What an FMU costs against the native plugin with the same equations (issue 24's speed items):
//   1. one right-hand side (output + derivatives at a new state, as an integrator asks) of the CSTR
//      FMU in model exchange through the fmu plugin's C table, against the native cstr plugin's;
//   2. one co-simulation step of 0.5 s (the FMU's own RK4 at 0.01 s, 50 sub-steps) against the
//      native plugin's derivatives driven by the same RK4 here;
//   3. starting an evaluation: fmi2Reset then set-up and initialisation, against a new instance
//      (fmi2FreeInstance + fmi2Instantiate + the same), through core/fmi; and the plugin's
//      reset + init; against one 100 s CSTR run (RK4 at 0.01 s through the plugin, model exchange);
//   4. a whole 100 s simulate-plant run under the runtime's CVODE (a recorded Tj table, dt 0.5 s),
//      the FMU in model exchange against the native plant, opening, probing and the CSV included;
//   5. the figure the issue bounds (<= 1.3x): the per-step cost of a CVODE run, the graph built
//      once, then Run after Run with the same Tj sequence (no opening, probing or CSV), FMU and
//      native alternating; medians and the spread of the paired per-round ratios, with CVODE's
//      step and right-hand-side counts to show both runs do the same work.
// Alternating A/B rounds, medians of 9 (5: of 21). Run: build/bin/bench_fmu (from the build's folder).
#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cicada/block.h"
#include "cicada/fmi/instance.hpp"
#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/plugin_registry.hpp"
#include "cicada/runtime/simulate_plant.hpp"
#include <fstream>

using Clock = std::chrono::steady_clock;
namespace cf = cicada::fmi;

namespace {

const cicada_block_api* Load(const std::string& library) {
  static const cicada_host_info host = {sizeof(cicada_host_info), CICADA_ABI_VERSION, CICADA_ABI_VERSION, 0, nullptr, nullptr};
  const std::string file = std::string(CICADA_PLUGIN_DIR) + "/cicada_" + library + ".so";
  void* h = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  auto entry = h ? reinterpret_cast<cicada_plugin_entry_fn>(dlsym(h, CICADA_PLUGIN_ENTRY_SYMBOL)) : nullptr;
  cicada_plugin_info info{};
  info.struct_size = sizeof info;
  info.abi_version = CICADA_ABI_VERSION;
  if (!entry || entry(&host, &info) != CICADA_OK) throw std::runtime_error("cannot load " + file);
  for (int i = 0; i < info.n_blocks; ++i)
    if (library == info.blocks[i]->name) return info.blocks[i];
  throw std::runtime_error("no block " + library);
}

struct Running {
  const cicada_block_api* api;
  cicada_block b = nullptr;
  int nx, nu, ny;
  Running(const cicada_block_api* a, const std::string& params, int x, int u, int y) : api(a), nx(x), nu(u), ny(y) {
    api->create(nullptr, nullptr, &b);
    if (api->configure(b, params.c_str()) != CICADA_OK) throw std::runtime_error(api->last_error(b));
    std::vector<double> x0(static_cast<std::size_t>(nx));
    if (api->init(b, 0.0, x0.data(), nx) != CICADA_OK) throw std::runtime_error(api->last_error(b));
  }
  ~Running() { api->destroy(b); }
  // One right-hand side at (t, x, u): output then derivatives, as the runtime's Rhs does.
  void Rhs(double t, const double* x, const double* u, double* dx) {
    double y[4];
    api->output(b, t, x, nx, u, nu, y, ny);
    api->derivatives(b, t, x, nx, u, nu, dx);
  }
};

// Median over 9 alternating rounds of a and b, in ns per unit.
void Pair(const char* what, long units, const std::function<void()>& a, const std::function<void()>& b) {
  std::vector<double> ta, tb;
  for (int round = 0; round < 9; ++round) {
    for (int which = 0; which < 2; ++which) {
      const auto s = Clock::now();
      (which ? b : a)();
      (which ? tb : ta).push_back(std::chrono::duration<double, std::nano>(Clock::now() - s).count() / units);
    }
  }
  std::sort(ta.begin(), ta.end());
  std::sort(tb.begin(), tb.end());
  std::printf("%-58s %10.1f ns %10.1f ns   ratio %.2f\n", what, ta[4], tb[4], ta[4] / tb[4]);
}

// RK4 at h over [0, span] of a block's right-hand side (Tj held), n steps.
void Rk4(Running& r, double h, int n, double* x, double Tj) {
  double k1[2], k2[2], k3[2], k4[2], y[2];
  for (int i = 0; i < n; ++i) {
    const double t = i * h;
    r.Rhs(t, x, &Tj, k1);
    for (int j = 0; j < 2; ++j) y[j] = x[j] + 0.5 * h * k1[j];
    r.Rhs(t + 0.5 * h, y, &Tj, k2);
    for (int j = 0; j < 2; ++j) y[j] = x[j] + 0.5 * h * k2[j];
    r.Rhs(t + 0.5 * h, y, &Tj, k3);
    for (int j = 0; j < 2; ++j) y[j] = x[j] + h * k3[j];
    r.Rhs(t + h, y, &Tj, k4);
    for (int j = 0; j < 2; ++j) x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
}

// The recorded Tj sequence of item 4, as a function of the step: steps of +6 / -4 K every 10 s
// with a ramp of 0.05 K per step inside each.
double RecordedTj(long k) { return 218.778 + (k / 20 % 2 ? 6.0 : -4.0) + 0.05 * (k % 20); }

class RecordedInputs : public cicada::runtime::InputProvider {
 public:
  void Inputs(long k, double, int, double* u, int) override { u[0] = RecordedTj(k); }
};

// A plant alone under CVODE with its input from RecordedInputs, built once: Run() is one 100 s run.
struct CvodeRun {
  cicada::runtime::Plan plan;
  std::unique_ptr<cicada::runtime::GraphInstance> graph;
  CvodeRun(cicada::runtime::PluginRegistry& registry, const std::string& type, const cicada::runtime::Json& params) {
    using cicada::runtime::Json;
    const Json cfg = {{"name", "bench"},
                      {"components", {{"plant", {{"type", type}, {"params", params}}}}},
                      {"simulation", {{"t0", 0.0}, {"t_end", 100.0}, {"dt", 0.5}, {"integrator", "cvode"},
                                      {"rtol", 1e-8}, {"atol", 1e-10}}}};
    cicada::runtime::BuildOptions bo;
    bo.external_inputs = true;
    plan = cicada::runtime::GraphBuilder(cicada::runtime::JsonDocument::Parse(cfg.dump(), "<bench " + type + ">"),
                                         registry, bo).Build();
    graph = std::make_unique<cicada::runtime::GraphInstance>(plan);
  }
  void Run() {
    RecordedInputs in;
    const cicada::runtime::Outcome out = graph->Run(nullptr, &in);
    if (out.reason != cicada::runtime::Outcome::Completed) throw std::runtime_error("bench run: " + out.message);
  }
};

// Item 5: n alternating rounds of `runs` runs each; per major step, medians, the quartiles of
// each and of the paired ratios (a round's FMU time over the same round's native time).
void CvodePerStep(CvodeRun& fmu, CvodeRun& native, int rounds, int runs) {
  std::vector<double> ta, tb, ratio;
  const double steps = static_cast<double>(fmu.plan.steps) * runs;
  for (int r = 0; r < rounds; ++r) {
    for (int which = 0; which < 2; ++which) {
      CvodeRun& c = which ? native : fmu;
      const auto s = Clock::now();
      for (int i = 0; i < runs; ++i) c.Run();
      (which ? tb : ta).push_back(std::chrono::duration<double, std::nano>(Clock::now() - s).count() / steps);
    }
    ratio.push_back(ta.back() / tb.back());
  }
  auto quartiles = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return std::vector<double>{v[n / 4], v[n / 2], v[(3 * n) / 4]};
  };
  const std::vector<double> a = quartiles(ta), b = quartiles(tb), q = quartiles(ratio);
  std::printf("5. a CVODE run (100 s, dt 0.5, rtol 1e-8), per major step, built once, %d rounds of %d runs:\n", rounds, runs);
  std::printf("   FMU    %8.1f ns  (quartiles %.1f .. %.1f)\n", a[1], a[0], a[2]);
  std::printf("   native %8.1f ns  (quartiles %.1f .. %.1f)\n", b[1], b[0], b[2]);
  std::printf("   ratio  %8.3f     (paired per round, quartiles %.3f .. %.3f)\n", q[1], q[0], q[2]);
  for (CvodeRun* c : {&fmu, &native}) {
    const cicada::runtime::IntegratorStatistics st = c->graph->integrator_statistics();
    std::printf("   %-6s CVODE steps %ld, right-hand sides %ld, Jacobians %ld per run\n", c == &fmu ? "FMU" : "native",
                st.steps, st.rhs, st.jacobians);
  }
}

}  // namespace

int main(int argc, char** argv) {
  // --cvode-only: item 5 alone (for callgrind: bench_fmu --cvode-only fmu|native ROUNDS)
  const std::string fmu_file = std::string(CICADA_TEST_FMU_DIR) + "/cstr.fmu";
  if (argc >= 2 && std::string(argv[1]) == "--cvode-only") {
    cicada::runtime::PluginRegistry registry;
    registry.LoadFolder(CICADA_PLUGIN_DIR);
    CvodeRun fmu_run(registry, "fmu", {{"file", fmu_file}}), native_run(registry, "cstr", cicada::runtime::Json::object());
    if (argc >= 4) {  // one side only, `runs` runs: for instruction counts
      CvodeRun& c = std::string(argv[2]) == "fmu" ? fmu_run : native_run;
      for (int i = 0, n = std::atoi(argv[3]); i < n; ++i) c.Run();
      return 0;
    }
    CvodePerStep(fmu_run, native_run, 21, 5);
    return 0;
  }
  const cicada_block_api* fmu = Load("fmu");
  const cicada_block_api* cstr = Load("cstr");
  Running me(fmu, "{\"file\": \"" + fmu_file + "\"}", 2, 1, 2);
  Running cs(fmu, "{\"file\": \"" + fmu_file + "\", \"interface\": \"co_simulation\", \"step\": 0.5}", 0, 1, 2);
  Running native(cstr, "{}", 2, 1, 4);
  std::printf("%-58s %13s %13s\n", "", "FMU", "native");

  const long kRhs = 200000;
  std::vector<double> xs(2 * kRhs);
  for (long i = 0; i < kRhs; ++i) xs[2 * i] = 0.1 + 1e-7 * (i % 1000), xs[2 * i + 1] = 367.0 + 1e-4 * (i % 777);
  const double Tj = 218.778;
  double sink = 0;
  auto rhs_loop = [&](Running& r) {
    return [&] {
      double dx[2];
      for (long i = 0; i < kRhs; ++i) r.Rhs(0.01 * i, &xs[2 * i], &Tj, dx), sink += dx[0];
    };
  };
  Pair("1. right-hand side, model exchange (output + derivatives)", kRhs, rhs_loop(me), rhs_loop(native));

  const int kSteps = 2000;
  Pair("2. a 0.5 s step: FMU doStep (RK4 0.01 inside) vs native RK4", kSteps,
       [&] {
         double t = 0, y[2];
         fmu->reset(cs.b);
         fmu->init(cs.b, 0.0, nullptr, 0);
         for (int i = 0; i < kSteps; ++i, t += 0.5) fmu->update(cs.b, t, &Tj, 1), fmu->output(cs.b, t + 0.5, nullptr, 0, &Tj, 1, y, 2);
         sink += y[1];
       },
       [&] {
         double x[2] = {0.1, 367.449};
         for (int i = 0; i < kSteps; ++i) Rk4(native, 0.01, 50, x, Tj);
         sink += x[1];
       });

  // 3. Starting an evaluation, through core/fmi: reset against a new instance.
  const cf::Fmu opened = cf::Fmu::Open(fmu_file);
  const cf::Variable* F = opened.description().Find("F");
  auto initialise = [&](cf::Instance& in) {
    in.SetValue(*F, 20.0);
    in.EnterInitializationMode({});
    in.ExitInitializationMode();
  };
  const int kStarts = 20000;
  for (const cf::Interface which : {cf::Interface::model_exchange, cf::Interface::co_simulation}) {
    auto make = [&]() -> std::unique_ptr<cf::Instance> {
      if (which == cf::Interface::model_exchange) return std::make_unique<cf::ModelExchange>(opened, "bench");
      return std::make_unique<cf::CoSimulation>(opened, "bench");
    };
    std::unique_ptr<cf::Instance> kept = make();
    const std::string label = std::string("3. start an evaluation, ") + cf::InterfaceName(which) + ": reset vs new instance";
    Pair(label.c_str(), kStarts,
         [&] { for (int i = 0; i < kStarts; ++i) kept->Reset(), initialise(*kept); },
         [&] { for (int i = 0; i < kStarts; ++i) { std::unique_ptr<cf::Instance> in = make(); initialise(*in); } });
  }
  Pair("   the plugin's reset + init (model exchange) vs a 100 s run", 1,
       [&] { for (int i = 0; i < 1000; ++i) { double x0[2]; fmu->reset(me.b); fmu->init(me.b, 0.0, x0, 2); } },
       [&] { double x[2] = {0.1, 367.449}; Rk4(me, 0.01, 10000, x, Tj); sink += x[0]; });
  std::printf("(the last line: 1000 reset + init against one 100 s run of 10,000 RK4 steps; ratio / 1000 per start)\n");

  cicada::runtime::PluginRegistry registry;
  registry.LoadFolder(CICADA_PLUGIN_DIR);
  const std::string table = "/tmp/bench_fmu_tj.csv";
  {
    std::ofstream out(table);
    out << "t,Tj\n";
    for (int k = 0; k <= 200; ++k) out << 0.5 * k << "," << 218.778 + (k / 20 % 2 ? 6.0 : -4.0) + 0.05 * (k % 20) << "\n";
  }
  auto simulate = [&](const std::string& plant, const cicada::runtime::Json& params) {
    return [&registry, &table, plant, params] {
      cicada::runtime::SimulatePlantOptions o;
      o.plant = plant, o.params = params, o.input_csv = table, o.output_csv = "/tmp/bench_fmu_" + plant + ".csv";
      o.dt = 0.5, o.integrator = "cvode", o.rtol = 1e-8, o.atol = 1e-10;
      cicada::runtime::SimulatePlant(registry, o);
    };
  };
  Pair("4. simulate-plant 100 s under CVODE (whole run, per run)", 1, simulate("fmu", {{"file", fmu_file}}),
       simulate("cstr", cicada::runtime::Json::object()));
  CvodeRun fmu_run(registry, "fmu", {{"file", fmu_file}}), native_run(registry, "cstr", cicada::runtime::Json::object());
  CvodePerStep(fmu_run, native_run, 21, 5);
  return sink == 12345.678 ? 1 : 0;
}
