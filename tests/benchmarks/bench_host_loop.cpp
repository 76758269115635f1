// Where the plugin-boundary ratio goes. The quick-start loop (bench_plugin_boundary) several ways
// in one process, over the same plugins: through the runtime (GraphInstance with the tracking
// objective) with its generic loop and with the loop kernel generated for the graph, and by a host loop written out by hand for this one graph, calling the same C
// tables with the same arguments: with the runtime's per-step divergence test and tracking sums,
// with the sums only, and with neither (nothing but the calls and the input copies: the boundary
// itself). Each against the inline C++ loop, interleaved, medians of 7 repetitions (or of the
// count given as the first argument). docs/performance.md reads the figures.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/metrics.hpp"
#include "quickstart_loop.hpp"

using namespace cicada::runtime;
using Clock = std::chrono::steady_clock;

namespace {

using quickstart::kSteps;

// One block made straight from its C table, as the runtime makes it.
struct Block {
  const cicada_block_api* api = nullptr;
  cicada_block h = nullptr;
  Block(const PluginRegistry& registry, const char* type, const Json& params) {
    api = registry.FindBlock(type)->api;
    if (api->create(PluginRegistry::HostInfo(), nullptr, &h) < 0 || api->configure(h, params.dump().c_str()) < 0) {
      std::fprintf(stderr, "%s: %s\n", type, h ? api->last_error(h) : "create failed");
      std::exit(1);
    }
  }
  ~Block() { api->destroy(h); }
  Block(const Block&) = delete;  // owns its handle
  Block& operator=(const Block&) = delete;
  void Start() {
    api->reset(h);
    if (api->init(h, 0.0, nullptr, 0) < 0) std::exit(1);
  }
};

// The hand-written host loop for sine -> PID -> NARX: signals {r, rd, rdd, ahead, u, y}, the PID's
// inputs {r, y} copied, the NARX advanced (ABI 1.2) at the end of the step, as the runtime runs
// this graph. kCheck: the runtime's divergence test (a finite sum of the signals no safe range
// covers, y in its safe range); kSums: the tracking objective's SAE, ISE and count.
template <bool kCheck, bool kSums>
[[gnu::noinline]] double HandLoop(Block& sine, Block& pid, Block& narx) {
  sine.Start(), pid.Start(), narx.Start();
  double sig[8] = {0}, pin[2] = {0};
  double sae = 0, ise = 0;
  long n = 0;
  auto out = sine.api->output;
  auto step = pid.api->step;
  auto advance = narx.api->advance;
  if (narx.api->output(narx.h, 0.0, nullptr, 0, sig + 4, 1, sig + 5, 1) < 0) return NAN;
  for (long k = 0; k <= kSteps; ++k) {
    const double t = k * quickstart::kDt;
    const bool last = k == kSteps;
    if (out(sine.h, t, nullptr, 0, nullptr, 0, sig, 4) < 0) return NAN;  // r, rd, rdd and ahead (preview 1)
    pin[0] = sig[0], pin[1] = sig[5];
    if ((last ? pid.api->output(pid.h, t, nullptr, 0, pin, 2, sig + 4, 1) : step(pid.h, t, pin, 2, sig + 4, 1)) < 0)
      return NAN;
    if (kCheck) {
      const double s = ((sig[0] + sig[1]) + (sig[2] + sig[3])) + sig[4];
      if (__builtin_expect(!(s - s == 0.0) | !((sig[5] >= -1e6) & (sig[5] <= 1e6)), 0)) return NAN;
    }
    if (kSums && k > 0) {
      const double e = sig[0] - sig[5];
      sae += std::fabs(e), ise += e * e, ++n;
    }
    if (last) break;
    if (advance(narx.h, t, sig + 4, 1, (k + 1) * quickstart::kDt, sig + 5, 1) < 0) return NAN;
  }
  return kSums ? sae + 0.0 * (ise + n) : 0.0;  // ise and n enter (times 0) so that they are computed
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  PluginRegistry registry;
  registry.LoadFolder(CICADA_PLUGIN_DIR);
  const Json pid_params = quickstart::PidParams();
  const Plan plan = quickstart::BuildPlan(registry);
  const TrackingPair pair = quickstart::Tracking(plan);
  GraphInstance g(plan), gk(plan);
  quickstart::UseLoopKernel(gk, pair);
  Block sine(registry, "sine", {{"period", 200.0}}), pid(registry, "pid", pid_params), narx(registry, "narx", Json::object());

  struct Way {
    const char* what;
    std::vector<double> ms;
    double sae = 0;
  };
  std::vector<Way> ways = {{"inline C++ (the baseline)", {}},
                           {"runtime: GraphInstance + tracking objective", {}},
                           {"runtime with the graph's loop kernel", {}},
                           {"hand-written host loop: checks + sums", {}},
                           {"hand-written host loop: sums only", {}},
                           {"hand-written host loop: calls + copies only", {}}};
  auto timed = [](auto f, Way& w) {
    const auto a = Clock::now();
    const double r = f();
    w.ms.push_back(std::chrono::duration<double>(Clock::now() - a).count() * 1e3);
    w.sae = r;
  };
  for (int rep = 0; rep < reps; ++rep) {
    timed([] { return quickstart::InlineLoop(); }, ways[0]);
    timed([&] {
      TrackingMetrics m(pair);
      return g.Run(&m).reason == Outcome::Completed ? m.sae_total() : NAN;
    }, ways[1]);
    timed([&] {
      TrackingMetrics m(pair);
      return gk.Run(&m).reason == Outcome::Completed ? m.sae_total() : NAN;
    }, ways[2]);
    timed([&] { return HandLoop<true, true>(sine, pid, narx); }, ways[3]);
    timed([&] { return HandLoop<false, true>(sine, pid, narx); }, ways[4]);
    timed([&] { return HandLoop<false, false>(sine, pid, narx); }, ways[5]);
  }
  const double base = quickstart::Median(ways[0].ms);
  std::printf("closed loop, %ld steps (sine -> PID -> NARX), median of %d, same process:\n", kSteps, reps);
  bool same = true;
  for (size_t i = 0; i < ways.size(); ++i) {
    const double ms = quickstart::Median(ways[i].ms);
    std::printf("  %-45s %8.2f ms  %6.1f ns/step  ratio %.3f\n", ways[i].what, ms, ms / kSteps * 1e6, ms / base);
    // Written so that a NaN (a loop that stopped on an error) is a mismatch too.
    if (i < 5 && !(std::fabs(ways[i].sae - ways[0].sae) <= 1e-9 * std::fabs(ways[0].sae))) same = false;
  }
  if (!same) {
    std::printf("  MISMATCH: the loops compute different SAE\n");
    return 1;
  }
  return 0;
}
