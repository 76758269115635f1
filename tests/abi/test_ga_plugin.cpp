// The ga optimizer plugin driven through the raw C ABI, as a host drives it: dlopen, negotiate,
// create / configure / init, then ask, evaluate, tell until done.
#include <doctest/doctest.h>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cicada/abi.h"
#include "cicada/optimizer.h"

namespace {
namespace ga_plugin_test {

using Objective = std::function<double(const double* x, int dim)>;

double Sphere(const double* x, int dim) {
  double s = 0;
  for (int j = 0; j < dim; ++j) s += x[j] * x[j];
  return s;
}

// Shifted so that the optimum (1.5, -0.5, ...) is neither the centre nor a corner of the box.
double ShiftedSphere(const double* x, int dim) {
  double s = 0;
  for (int j = 0; j < dim; ++j) s += std::pow(x[j] - (j % 2 ? -0.5 : 1.5), 2);
  return s;
}

const cicada_host_info kHost = {sizeof(cicada_host_info), CICADA_ABI_VERSION, CICADA_ABI_VERSION,
                                0, nullptr, nullptr};

// Loads cicada_ga.so once (it stays loaded) and returns its "ga" optimizer table.
const cicada_optimizer_api* Ga() {
  static const cicada_optimizer_api* api = [] {
    const std::string path = std::string(CICADA_PLUGIN_DIR) + "/cicada_ga.so";
    void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    INFO("dlopen ", path, ": ", (lib ? "" : dlerror()));
    REQUIRE(lib != nullptr);
    void* symbol = dlsym(lib, CICADA_PLUGIN_ENTRY_SYMBOL);
    REQUIRE(symbol != nullptr);
    auto entry = reinterpret_cast<cicada_plugin_entry_fn>(symbol);
    static cicada_plugin_info info{};
    info.struct_size = sizeof info;
    info.abi_version = CICADA_ABI_VERSION;
    REQUIRE(entry(&kHost, &info) == CICADA_OK);
    CHECK(info.abi_version == CICADA_ABI_VERSION);
    REQUIRE(info.n_optimizers == 1);
    const cicada_optimizer_api* a = info.optimizers[0];
    REQUIRE(a->struct_size >= sizeof(cicada_optimizer_api));
    CHECK(std::strcmp(a->name, "ga") == 0);
    CHECK(a->kind == CICADA_KIND_OPTIMIZER);
    return a;
  }();
  return api;
}

// A search box; owns the arrays a cicada_problem points to.
struct Box {
  std::vector<double> lower, upper;
  std::vector<int32_t> is_integer, group_id;
  uint64_t seed = 1;
  int64_t max_evaluations = 0;

  Box(int dim, double lo, double hi)
      : lower(dim, lo), upper(dim, hi), is_integer(dim, 0), group_id(dim, 0) {}
  int dim() const { return static_cast<int>(lower.size()); }
  cicada_problem Problem() const {
    cicada_problem p{};
    p.struct_size = sizeof p;
    p.abi_version = CICADA_ABI_VERSION;
    p.dim = dim();
    p.n_groups = 1;
    p.lower = lower.data();
    p.upper = upper.data();
    p.is_integer = is_integer.data();
    p.group_id = group_id.data();
    p.seed = seed;
    p.max_evaluations = max_evaluations;
    return p;
  }
};

// One optimizer instance, destroyed with the scope.
struct Instance {
  const cicada_optimizer_api* api;
  cicada_optimizer handle = nullptr;

  explicit Instance(const cicada_optimizer_api* a) : api(a) {
    REQUIRE(api->create(&kHost, nullptr, &handle) == CICADA_OK);
    REQUIRE(handle != nullptr);
  }
  ~Instance() {
    if (handle) api->destroy(handle);
  }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  std::string error() const { return api->last_error(handle); }
  void Start(const std::string& params, const Box& box) {
    INFO(error());
    REQUIRE(api->configure(handle, params.c_str()) == CICADA_OK);
    const cicada_problem p = box.Problem();
    REQUIRE(api->init(handle, &p) == CICADA_OK);
  }
  nlohmann::json Report() const { return nlohmann::json::parse(api->report(handle)); }
};

struct Outcome {
  std::vector<double> x;
  double f = 0;
  int64_t evaluations = 0;
  nlohmann::json report;
};

// The host's loop: asks up to `batch` at a time, tells back in reverse order (one tell per
// candidate when `split_tells`), checking bounds, whole numbers and fresh increasing ids.
Outcome Drive(Instance& opt, const Box& box, const Objective& f, int batch,
              bool split_tells = false) {
  const int dim = box.dim();
  std::vector<double> x(static_cast<size_t>(batch) * dim);
  std::vector<int64_t> ids(batch);
  int64_t last_id = -1, outside = 0, fractional = 0, stale_ids = 0;
  Outcome out;
  while (!opt.api->is_done(opt.handle)) {
    int32_t n = -1;
    REQUIRE(opt.api->ask(opt.handle, batch, x.data(), ids.data(), &n) == CICADA_OK);
    REQUIRE(n >= 0);
    REQUIRE(n <= batch);
    if (n == 0) {
      REQUIRE(opt.api->is_done(opt.handle));
      break;
    }
    std::vector<double> fit(n);
    std::vector<int32_t> status(n, CICADA_EVAL_COMPLETE);
    for (int k = 0; k < n; ++k) {
      const double* xk = &x[static_cast<size_t>(k) * dim];
      for (int j = 0; j < dim; ++j) {
        outside += xk[j] < box.lower[j] || xk[j] > box.upper[j];
        fractional += box.is_integer[j] && xk[j] != std::round(xk[j]);
      }
      stale_ids += ids[k] <= last_id;
      last_id = ids[k];
      fit[k] = f(xk, dim);
      if (std::isnan(fit[k])) status[k] = CICADA_EVAL_FAILED;
    }
    std::reverse(ids.begin(), ids.begin() + n);
    std::reverse(fit.begin(), fit.begin() + n);
    std::reverse(status.begin(), status.begin() + n);
    if (split_tells) {
      for (int k = 0; k < n; ++k)
        REQUIRE(opt.api->tell(opt.handle, 1, &ids[k], &fit[k], &status[k]) == CICADA_OK);
    } else {
      REQUIRE(opt.api->tell(opt.handle, n, ids.data(), fit.data(), status.data()) == CICADA_OK);
    }
    out.evaluations += n;
  }
  CHECK(outside == 0);
  CHECK(fractional == 0);
  CHECK(stale_ids == 0);
  out.x.resize(dim);
  REQUIRE(opt.api->recommend(opt.handle, out.x.data(), &out.f) == CICADA_OK);
  out.report = opt.Report();
  return out;
}

Outcome Minimise(const std::string& params, const Box& box, const Objective& f, int batch = 1000) {
  Instance opt(Ga());
  opt.Start(params, box);
  return Drive(opt, box, f, batch);
}

bool SameBits(const Outcome& a, const Outcome& b) {
  return a.x.size() == b.x.size() && std::memcmp(&a.f, &b.f, sizeof a.f) == 0 &&
         std::memcmp(a.x.data(), b.x.data(), sizeof(double) * a.x.size()) == 0;
}

}  // namespace ga_plugin_test
}  // namespace

using namespace ga_plugin_test;  // NOLINT: this file's helpers only

TEST_CASE("ga plugin: describes its parameters with bounds") {
  const auto d = nlohmann::json::parse(Ga()->describe());
  CHECK(d["kind"] == "optimizer");
  CHECK(d["name"] == "ga");
  CHECK(d["sequential_only"] == false);
  std::map<std::string, nlohmann::json> params;
  for (const auto& p : d["parameters"]) params[p["name"]] = p;
  for (const char* name :
       {"population_size", "generations", "elite_count", "crossover_fraction", "bits_per_variable",
        "selection", "tournament_size", "mutation_scale", "mutation_shrink", "stall_generations",
        "function_tolerance"}) {
    CAPTURE(name);
    REQUIRE(params.count(name) == 1);
    CHECK_FALSE(params[name]["doc"].get<std::string>().empty());
    if (params[name]["type"] != "string") {
      CHECK(params[name]["min"].is_number());
      CHECK(params[name]["max"].is_number());
    }
  }
  CHECK(params["population_size"]["default"] == 50);
  CHECK(params["elite_count"]["default"] == -1);
  CHECK(params["crossover_fraction"]["default"] == 0.8);
  CHECK(params["bits_per_variable"]["default"] == 20);
  CHECK(params["bits_per_variable"]["max"] == 52);
  CHECK(params["selection"]["choices"] == nlohmann::json({"stochastic_uniform", "tournament"}));
}

TEST_CASE("ga plugin: minimises a shifted 4-D sphere") {
  Box box(4, -5.12, 5.12);
  const Outcome r = Minimise(R"({"generations": 150})", box, ShiftedSphere);
  // From f ~ 47 at a random point. Measured 0.033 here; worst 0.056, mean 0.013 over seeds 0..39.
  CHECK(r.f < 0.1);
  CHECK(std::abs(r.x[0] - 1.5) < 0.3);
  CHECK(std::abs(r.x[1] + 0.5) < 0.3);
  CHECK(r.evaluations == 50 + 149 * 47);
  CHECK(r.report["evaluations"] == r.evaluations);
  CHECK(r.report["stop_reason"] == "generations");
  CHECK(r.report["elite_count"] == 3);
  CHECK(r.report["chromosome_bits"] == 80);
  const auto& h = r.report["history"];
  REQUIRE(h.size() == 150);
  CHECK(h[0]["generation"] == 0);
  CHECK(h[0]["evaluations"] == 50);
  CHECK(h[1]["evaluations"] == 97);
  CHECK(h[149]["best"].get<double>() == r.f);
  for (size_t g = 1; g < h.size(); ++g) CHECK(h[g]["best"].get<double>() <= h[g - 1]["best"].get<double>());
}

TEST_CASE("ga plugin: small asks and split, reordered tells change nothing") {
  Box box(3, -2, 2);
  box.seed = 77;
  const std::string params = R"({"population_size": 20, "generations": 15, "elite_count": 2})";
  const Outcome whole = Minimise(params, box, Sphere);
  Instance opt(Ga());
  opt.Start(params, box);
  const Outcome pieces = Drive(opt, box, Sphere, 7, /*split_tells=*/true);
  CHECK(pieces.evaluations == 20 + 14 * 18);
  CHECK(SameBits(whole, pieces));
  CHECK(whole.report == pieces.report);
}

TEST_CASE("ga plugin: the generation advances only once all of it is told") {
  Box box(2, -1, 1);
  Instance opt(Ga());
  opt.Start(R"({"population_size": 6, "elite_count": 1, "generations": 3})", box);
  std::vector<double> x(6 * 2);
  std::vector<int64_t> ids(6);
  int32_t n = 0;
  REQUIRE(opt.api->ask(opt.handle, 4, x.data(), ids.data(), &n) == CICADA_OK);
  CHECK(n == 4);
  REQUIRE(opt.api->ask(opt.handle, 4, x.data() + 8, ids.data() + 4, &n) == CICADA_OK);
  CHECK(n == 2);
  REQUIRE(opt.api->ask(opt.handle, 4, x.data(), ids.data(), &n) == CICADA_OK);
  CHECK(n == 0);  // all handed out, none told: wait
  CHECK_FALSE(opt.api->is_done(opt.handle));
  for (int k = 0; k < 6; ++k) CHECK(ids[k] == k);
  std::vector<double> f(6, 1.0);
  REQUIRE(opt.api->tell(opt.handle, 5, ids.data(), f.data(), nullptr) == CICADA_OK);
  REQUIRE(opt.api->ask(opt.handle, 4, x.data(), ids.data(), &n) == CICADA_OK);
  CHECK(n == 0);  // one tell still missing
  int64_t last = 5;
  REQUIRE(opt.api->tell(opt.handle, 1, &last, f.data(), nullptr) == CICADA_OK);
  REQUIRE(opt.api->ask(opt.handle, 10, x.data(), ids.data(), &n) == CICADA_OK);
  CHECK(n == 5);       // the elite is kept, not re-evaluated
  CHECK(ids[0] == 6);  // ids keep increasing across generations
  CHECK(opt.Report()["history"].size() == 1);
}

TEST_CASE("ga plugin: honours the task's evaluation budget exactly") {
  Box box(4, -1, 1);
  box.max_evaluations = 250;  // 50, then 47 a generation: 50 + 4 * 47 = 238, and 12 more
  const Outcome r = Minimise("{}", box, Sphere, 16);
  CHECK(r.evaluations == 250);
  CHECK(r.report["stop_reason"] == "budget");
  CHECK(r.report["history"].back()["evaluations"] == 250);
  CHECK(r.report["history"].size() == 6);
}

TEST_CASE("ga plugin: same seed, same bits, another seed, another run") {
  Box box(4, -3, 3);
  const std::string params = R"({"generations": 20, "selection": "tournament"})";
  auto run = [&](uint64_t seed) {
    box.seed = seed;
    return Minimise(params, box, ShiftedSphere);
  };
  const Outcome a = run(5), b = run(5), c = run(6);
  CHECK(SameBits(a, b));
  CHECK(a.report == b.report);
  CHECK_FALSE(SameBits(a, c));
}

TEST_CASE("ga plugin: integer variables get whole numbers") {
  Box box(3, -4.5, 4.5);
  box.is_integer = {1, 0, 1};
  const Outcome r = Minimise(R"({"generations": 80})", box, ShiftedSphere);  // Drive checks
  // The optimum 1.5 of dimensions 0 and 2 lies halfway between two whole numbers.
  CHECK((r.x[0] == 1.0 || r.x[0] == 2.0));
  CHECK(std::abs(r.x[1] + 0.5) < 0.05);
  CHECK((r.x[2] == 1.0 || r.x[2] == 2.0));
  CHECK(r.f == doctest::Approx(0.5).epsilon(0.02));
}

TEST_CASE("ga plugin: failed evaluations count as worst") {
  Box box(2, -2, 2);
  const Outcome r = Minimise(R"({"generations": 80})", box, [](const double* x, int dim) {
    return x[0] > 0.5 ? std::numeric_limits<double>::quiet_NaN() : ShiftedSphere(x, dim);
  });
  CHECK(r.x[0] <= 0.5);
  CHECK(std::isfinite(r.f));
  CHECK(r.f < 1.2);  // the constrained optimum is 1.0, at (0.5, -0.5)
}

TEST_CASE("ga plugin: a bad tell is refused, and reset makes the instance usable again") {
  Box box(2, -1, 1);
  Instance opt(Ga());
  opt.Start(R"({"generations": 60})", box);
  std::vector<double> x(50 * 2);
  std::vector<int64_t> ids(50);
  int32_t n = 0;
  REQUIRE(opt.api->ask(opt.handle, 50, x.data(), ids.data(), &n) == CICADA_OK);
  const int64_t never_asked = 1000;
  const double f = 0;
  CHECK(opt.api->tell(opt.handle, 1, &never_asked, &f, nullptr) == CICADA_ERROR);
  CHECK(opt.error().find("1000") != std::string::npos);
  CHECK(opt.api->ask(opt.handle, 50, x.data(), ids.data(), &n) == CICADA_ERROR);  // unusable
  REQUIRE(opt.api->reset(opt.handle) == CICADA_OK);
  const cicada_problem p = box.Problem();
  REQUIRE(opt.api->init(opt.handle, &p) == CICADA_OK);
  const Outcome r = Drive(opt, box, Sphere, 50);
  CHECK(r.f < 1e-3);
}

TEST_CASE("ga plugin: configure refuses bad values by name") {
  {
    Instance opt(Ga());
    CHECK(opt.api->configure(opt.handle, R"({"selection": "roulette"})") == CICADA_ERROR);
    CHECK(opt.error().find("selection") != std::string::npos);
  }
  {
    Instance opt(Ga());
    CHECK(opt.api->configure(opt.handle, R"({"population_size": 10, "elite_count": 10})") ==
          CICADA_ERROR);
    CHECK(opt.error().find("elite_count") != std::string::npos);
  }
  {
    Instance opt(Ga());
    CHECK(opt.api->configure(opt.handle, R"({"bits_per_variable": 60})") == CICADA_ERROR);
    CHECK(opt.error().find("bits_per_variable") != std::string::npos);
  }
  {
    Instance opt(Ga());
    Box box(1, 0, 1);
    box.upper[0] = std::numeric_limits<double>::infinity();
    REQUIRE(opt.api->configure(opt.handle, "{}") == CICADA_OK);
    const cicada_problem p = box.Problem();
    CHECK(opt.api->init(opt.handle, &p) == CICADA_ERROR);
    CHECK(opt.error().find("unbounded") != std::string::npos);
  }
}
