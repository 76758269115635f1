// The optimizer plugins (pso, cpso, nlopt) driven through the raw C ABI, as a host drives them:
// dlopen, negotiate, create / configure / init, then ask, evaluate, tell until done.
#include <doctest/doctest.h>

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cicada/abi.h"
#include "cicada/optimizer.h"

namespace {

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

// Loads a plugin library once (it stays loaded, as the host info must outlive it) and returns the
// optimizer table called `name`.
const cicada_optimizer_api* LoadOptimizer(const std::string& file, const char* name) {
  static std::map<std::string, cicada_plugin_info> loaded;
  auto it = loaded.find(file);
  if (it == loaded.end()) {
    const std::string path = std::string(CICADA_PLUGIN_DIR) + "/" + file;
    void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    INFO("dlopen ", path, ": ", (lib ? "" : dlerror()));
    REQUIRE(lib != nullptr);
    void* symbol = dlsym(lib, CICADA_PLUGIN_ENTRY_SYMBOL);
    REQUIRE(symbol != nullptr);
    auto entry = reinterpret_cast<cicada_plugin_entry_fn>(symbol);
    cicada_plugin_info info{};
    info.struct_size = sizeof info;
    info.abi_version = CICADA_ABI_VERSION;
    REQUIRE(entry(&kHost, &info) == CICADA_OK);
    CHECK(info.abi_version == CICADA_ABI_VERSION);
    it = loaded.emplace(file, info).first;
  }
  const cicada_plugin_info& info = it->second;
  for (int i = 0; i < info.n_optimizers; ++i) {
    const cicada_optimizer_api* api = info.optimizers[i];
    REQUIRE(api->struct_size >= sizeof(cicada_optimizer_api));
    if (std::strcmp(api->name, name) == 0) {
      CHECK(api->kind == CICADA_KIND_OPTIMIZER);
      return api;
    }
  }
  FAIL("no optimizer '" << name << "' in " << file);
  return nullptr;
}

const cicada_optimizer_api* Pso() { return LoadOptimizer("cicada_pso.so", "pso"); }
const cicada_optimizer_api* Nlopt() { return LoadOptimizer("cicada_nlopt.so", "nlopt"); }
const cicada_optimizer_api* Cpso() { return LoadOptimizer("cicada_cpso.so", "cpso"); }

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
    p.n_groups = 1 + *std::max_element(group_id.begin(), group_id.end());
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

// The host's loop. Asks up to `batch` candidates at a time and tells them back in reverse order,
// one tell per candidate when `split_tells`, checking on the way that every candidate lies in the
// box (whole numbers on integer dimensions) and that ids are fresh and increasing.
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
      REQUIRE(opt.api->is_done(opt.handle));  // nothing outstanding here, so 0 means done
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
    }
    std::reverse(ids.begin(), ids.begin() + n);
    std::reverse(fit.begin(), fit.begin() + n);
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

Outcome Minimise(const cicada_optimizer_api* api, const std::string& params, const Box& box,
                 const Objective& f, int batch = 1000) {
  Instance opt(api);
  opt.Start(params, box);
  return Drive(opt, box, f, batch);
}

bool SameBits(const Outcome& a, const Outcome& b) {
  return a.x.size() == b.x.size() && std::memcmp(&a.f, &b.f, sizeof a.f) == 0 &&
         std::memcmp(a.x.data(), b.x.data(), sizeof(double) * a.x.size()) == 0;
}

// Runs f on another thread and reports whether it returned within a generous limit. A hang guard
// only: the assertion is "returns", not "returns fast".
bool ReturnsInTime(std::function<void()> f) {
  auto done = std::make_shared<std::promise<void>>();
  std::future<void> fut = done->get_future();
  std::thread([f = std::move(f), done] {
    f();
    done->set_value();
  }).detach();
  return fut.wait_for(std::chrono::seconds(60)) == std::future_status::ready;
}

}  // namespace

// ---------------------------------------------------------------------------------------- pso

TEST_CASE("pso plugin: describes its parameters") {
  const auto d = nlohmann::json::parse(Pso()->describe());
  CHECK(d["kind"] == "optimizer");
  CHECK(d["name"] == "pso");
  std::map<std::string, nlohmann::json> params;
  for (const auto& p : d["parameters"]) params[p["name"]] = p;
  for (const char* name : {"swarm_size", "generations", "w", "c1", "c2", "vmax_fraction",
                           "coefficients", "stall_generations", "function_tolerance"})
    CHECK_MESSAGE(params.count(name) == 1, name);
  CHECK(params["swarm_size"]["default"] == 40);
  CHECK(params["swarm_size"]["type"] == "integer");
  CHECK(params["w"]["default"] == 0.7298);
  CHECK(params["coefficients"]["choices"] == nlohmann::json({"per_dimension", "per_particle"}));
  CHECK(d["sequential_only"] == false);
}

TEST_CASE("pso plugin: minimises a 5-D sphere") {
  Box box(5, -5.12, 5.12);
  const Outcome r = Minimise(Pso(), "{}", box, ShiftedSphere);
  CHECK(r.f < 1e-6);
  CHECK(r.x[0] == doctest::Approx(1.5).epsilon(1e-3));
  CHECK(r.x[1] == doctest::Approx(-0.5).epsilon(1e-3));
  CHECK(r.evaluations == 40 * 100);
  CHECK(r.report["evaluations"] == 4000);
  CHECK(r.report["stop_reason"] == "generations");
  const auto& h = r.report["history"];
  REQUIRE(h.size() == 100);
  CHECK(h[0]["generation"] == 0);
  CHECK(h[0]["evaluations"] == 40);
  CHECK(h[99]["evaluations"] == 4000);
  CHECK(h[99]["best"].get<double>() == r.f);
}

TEST_CASE("pso plugin: small asks and split, reordered tells change nothing") {
  Box box(3, -2, 2);
  box.seed = 77;
  const std::string params = R"({"swarm_size": 20, "generations": 15})";
  const Outcome whole = Minimise(Pso(), params, box, Sphere);
  Instance opt(Pso());
  opt.Start(params, box);
  const Outcome pieces = Drive(opt, box, Sphere, 7, /*split_tells=*/true);
  CHECK(pieces.evaluations == 20 * 15);
  CHECK(SameBits(whole, pieces));
}

TEST_CASE("pso plugin: the generation advances only once all of it is told") {
  Box box(2, -1, 1);
  Instance opt(Pso());
  opt.Start(R"({"swarm_size": 6, "generations": 3})", box);
  std::vector<double> x(6 * 2);
  std::vector<int64_t> ids(6);
  int32_t n = 0;
  REQUIRE(opt.api->ask(opt.handle, 4, x.data(), ids.data(), &n) == CICADA_OK);
  CHECK(n == 4);
  REQUIRE(opt.api->ask(opt.handle, 4, x.data() + 8, ids.data() + 4, &n) == CICADA_OK);
  CHECK(n == 2);  // the rest of the generation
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
  CHECK(n == 6);
  CHECK(ids[0] == 6);  // ids keep increasing across generations
  CHECK(opt.Report()["history"].size() == 1);
}

TEST_CASE("pso plugin: honours the task's evaluation budget exactly") {
  Box box(4, -1, 1);
  box.max_evaluations = 250;  // 6 generations of 40 and one of 10
  const Outcome r = Minimise(Pso(), "{}", box, Sphere, 16);
  CHECK(r.evaluations == 250);
  CHECK(r.report["stop_reason"] == "budget");
  CHECK(r.report["history"].back()["evaluations"] == 250);
}

TEST_CASE("pso plugin: same seed, same bits, another seed, another run") {
  Box box(4, -3, 3);
  const std::string params = R"({"generations": 20, "coefficients": "per_particle"})";
  auto run = [&](uint64_t seed) {
    box.seed = seed;
    return Minimise(Pso(), params, box, ShiftedSphere);
  };
  const Outcome a = run(5), b = run(5), c = run(6);
  CHECK(SameBits(a, b));
  CHECK(a.report == b.report);
  CHECK_FALSE(SameBits(a, c));
}

TEST_CASE("pso plugin: integer variables get whole numbers") {
  Box box(3, -4.5, 4.5);
  box.is_integer = {1, 0, 1};
  const Outcome r = Minimise(Pso(), R"({"generations": 40})", box, ShiftedSphere);  // Drive checks
  // The optimum 1.5 of dimensions 0 and 2 lies halfway between two whole numbers.
  CHECK((r.x[0] == 1.0 || r.x[0] == 2.0));
  CHECK(r.x[1] == doctest::Approx(-0.5).epsilon(1e-3));
  CHECK((r.x[2] == 1.0 || r.x[2] == 2.0));
  CHECK(r.f == doctest::Approx(0.5).epsilon(1e-6));
}

TEST_CASE("pso plugin: failed evaluations count as worst") {
  Box box(2, -2, 2);
  // Everything right of x0 = 0.5 "fails": the optimum at x0 = 1.5 is out of reach.
  const Outcome r = Minimise(Pso(), R"({"generations": 60})", box, [](const double* x, int dim) {
    return x[0] > 0.5 ? std::numeric_limits<double>::quiet_NaN() : ShiftedSphere(x, dim);
  });
  CHECK(r.x[0] <= 0.5);
  CHECK(r.x[0] == doctest::Approx(0.5).epsilon(1e-3));
  CHECK(r.f == doctest::Approx(1.0).epsilon(1e-3));
}

TEST_CASE("pso plugin: a bad tell is refused, and reset makes the instance usable again") {
  Box box(2, -1, 1);
  Instance opt(Pso());
  opt.Start("{}", box);
  std::vector<double> x(40 * 2);
  std::vector<int64_t> ids(40);
  int32_t n = 0;
  REQUIRE(opt.api->ask(opt.handle, 40, x.data(), ids.data(), &n) == CICADA_OK);
  const int64_t never_asked = 1000;
  const double f = 0;
  CHECK(opt.api->tell(opt.handle, 1, &never_asked, &f, nullptr) == CICADA_ERROR);
  CHECK(opt.error().find("1000") != std::string::npos);
  CHECK(opt.api->ask(opt.handle, 40, x.data(), ids.data(), &n) == CICADA_ERROR);  // unusable
  REQUIRE(opt.api->reset(opt.handle) == CICADA_OK);
  const cicada_problem p = box.Problem();
  REQUIRE(opt.api->init(opt.handle, &p) == CICADA_OK);
  const Outcome r = Drive(opt, box, Sphere, 40);
  CHECK(r.f < 1e-6);
}

TEST_CASE("pso plugin: configure refuses a value outside the choices") {
  Instance opt(Pso());
  CHECK(opt.api->configure(opt.handle, R"({"coefficients": "per_swarm"})") == CICADA_ERROR);
  CHECK(opt.error().find("coefficients") != std::string::npos);
}

TEST_CASE("pso plugin: inertia schedules are parameters, and a bad range is refused") {
  const auto d = nlohmann::json::parse(Pso()->describe());
  std::map<std::string, nlohmann::json> params;
  for (const auto& p : d["parameters"]) params[p["name"]] = p;
  CHECK(params["inertia"]["default"] == "constant");
  CHECK(params["inertia"]["choices"] ==
        nlohmann::json({"constant", "linear", "exponential", "adaptive"}));
  CHECK(params["w_min"]["default"] == 0.1);
  CHECK(params["w_max"]["default"] == 1.1);
  Box box(5, -5.12, 5.12);
  for (const char* schedule : {"linear", "exponential", "adaptive"}) {
    CAPTURE(schedule);
    const std::string params_json = std::string(R"({"inertia": ")") + schedule +
                                    R"(", "w_min": 0.4, "w_max": 0.9, "generations": 150})";
    const Outcome r = Minimise(Pso(), params_json, box, ShiftedSphere);
    CHECK(r.f < 1e-4);
  }
  Instance opt(Pso());
  CHECK(opt.api->configure(opt.handle, R"({"inertia": "linear", "w_min": 0.9, "w_max": 0.4})") ==
        CICADA_ERROR);
  CHECK(opt.error().find("w_min") != std::string::npos);
}

// --------------------------------------------------------------------------------------- cpso

namespace {

// Six variables in three declared groups, interleaved: group 0 = {1, 3}, 1 = {0, 2}, 2 = {4, 5}.
Box GroupedBox() {
  Box box(6, -3, 3);
  box.group_id = {1, 0, 1, 0, 2, 2};
  return box;
}

// A shifted sphere plus a coupling inside each declared group (none across groups).
double GroupedBowl(const double* x, int dim) {
  return ShiftedSphere(x, dim) + 0.5 * (x[1] * x[3] + x[0] * x[2] + x[4] * x[5]);
}

}  // namespace

TEST_CASE("cpso plugin: describes its parameters with Table 12's defaults") {
  const auto d = nlohmann::json::parse(Cpso()->describe());
  CHECK(d["kind"] == "optimizer");
  CHECK(d["name"] == "cpso");
  std::map<std::string, nlohmann::json> params;
  for (const auto& p : d["parameters"]) params[p["name"]] = p;
  CHECK(params["swarm_size"]["default"] == 25);
  CHECK(params["generations"]["default"] == 400);
  CHECK(params["w"]["default"] == 0.5);
  CHECK(params["c1"]["default"] == 1.65);
  CHECK(params["c2"]["default"] == 1.65);
  CHECK(params["vmax_fraction"]["default"] == 0.2);
  CHECK(params["epsilon"]["default"] == 0.2);
  CHECK(params["partition"]["choices"] == nlohmann::json({"groups", "random"}));
  CHECK(params["mode"]["choices"] == nlohmann::json({"cooperative", "decentralised"}));
  CHECK(params["inertia"]["choices"] ==
        nlohmann::json({"constant", "linear", "exponential", "adaptive"}));
  CHECK(d["sequential_only"] == false);
}

TEST_CASE("cpso plugin: one swarm per declared group, and each batch moves only its group") {
  const Box box = GroupedBox();
  std::vector<std::vector<double>> seen;
  const Outcome r = Minimise(Cpso(), R"({"swarm_size": 10, "generations": 60})", box,
                             [&](const double* x, int dim) {
                               seen.emplace_back(x, x + dim);
                               return GroupedBowl(x, dim);
                             });
  CHECK(r.evaluations == 60 * 3 * 10);
  CHECK(r.f == GroupedBowl(r.x.data(), 6));

  // Swarms in group-id order: {1, 3}, {0, 2}, {4, 5}; batch b belongs to swarm b % 3.
  const std::vector<std::vector<int>> dims = {{1, 3}, {0, 2}, {4, 5}};
  int64_t strays = 0;
  for (size_t b = 0; b * 10 < seen.size(); ++b) {
    const auto& own = dims[b % 3];
    for (size_t i = b * 10 + 1; i < (b + 1) * 10; ++i)
      for (int j = 0; j < 6; ++j)
        if (std::find(own.begin(), own.end(), j) == own.end())
          strays += seen[i][j] != seen[b * 10][j];  // the context is the same for the whole batch
  }
  CHECK(strays == 0);

  const auto& rep = r.report;
  REQUIRE(rep["swarms"].size() == 3);
  for (int k = 0; k < 3; ++k) {
    CAPTURE(k);
    const auto& sw = rep["swarms"][k];
    CHECK(sw["group"] == k);
    CHECK(sw["dims"] == nlohmann::json(dims[k]));
    CHECK(sw["size"] == 10);
    REQUIRE(sw["history"].size() == 60);
    CHECK(sw["history"][0]["generation"] == 0);
    CHECK(sw["history"][59]["evaluations"] == 600);
    CHECK(sw["history"][59]["best"].get<double>() >= r.f);
  }
  CHECK(rep["swarms"][2]["history"][59]["best"].get<double>() == r.f);
  REQUIRE(rep["history"].size() == 60);
  CHECK(rep["history"][59]["evaluations"] == 1800);
  CHECK(rep["history"][59]["best"].get<double>() == r.f);
  CHECK(rep["resets"].is_number_integer());
  CHECK(rep["stop_reason"] == "generations");
  CHECK(rep["mode"] == "cooperative");
}

TEST_CASE("cpso plugin: finds the coupled optimum of a grouped bowl") {
  // Coupled within the groups: the optimum is not ShiftedSphere's, and CPSO gets below it.
  const Outcome r = Minimise(Cpso(), R"({"swarm_size": 15, "generations": 150})", GroupedBox(),
                             GroupedBowl);
  std::vector<double> shifted = {1.5, -0.5, 1.5, -0.5, 1.5, -0.5};
  CHECK(r.f < GroupedBowl(shifted.data(), 6) - 1e-3);
}

TEST_CASE("cpso plugin: a random partition keeps the group sizes and is seeded") {
  Box box(8, -2, 2);
  box.group_id = {0, 0, 0, 1, 1, 2, 2, 2};
  const std::string params = R"({"swarm_size": 6, "generations": 5, "partition": "random"})";
  const Outcome a = Minimise(Cpso(), params, box, Sphere);
  const Outcome b = Minimise(Cpso(), params, box, Sphere);
  std::vector<int> all;
  bool same_as_declared = true;
  const std::vector<std::vector<int>> declared = {{0, 1, 2}, {3, 4}, {5, 6, 7}};
  REQUIRE(a.report["swarms"].size() == 3);
  for (int k = 0; k < 3; ++k) {
    const auto dims = a.report["swarms"][k]["dims"].get<std::vector<int>>();
    CHECK(dims.size() == declared[k].size());
    same_as_declared = same_as_declared && dims == declared[k];
    all.insert(all.end(), dims.begin(), dims.end());
  }
  std::sort(all.begin(), all.end());
  CHECK(all == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7});
  CHECK(a.report["swarms"] == b.report["swarms"]);
  bool any_differs = !same_as_declared;
  for (uint64_t seed = 2; seed < 8 && !any_differs; ++seed) {
    box.seed = seed;
    const Outcome c = Minimise(Cpso(), params, box, Sphere);
    for (int k = 0; k < 3; ++k)
      any_differs = any_differs || c.report["swarms"][k]["dims"] != nlohmann::json(declared[k]);
  }
  CHECK(any_differs);
  CHECK(a.report["partition"] == "random");
}

TEST_CASE("cpso plugin: budget exactly, and small asks with split tells change nothing") {
  Box box = GroupedBox();
  box.max_evaluations = 517;
  box.seed = 31;
  const std::string params = R"({"swarm_size": 12, "inertia": "adaptive", "w_min": 0.1, "w_max": 1.1})";
  const Outcome whole = Minimise(Cpso(), params, box, GroupedBowl);
  CHECK(whole.evaluations == 517);
  CHECK(whole.report["evaluations"] == 517);
  CHECK(whole.report["stop_reason"] == "budget");
  CHECK(whole.report["history"].back()["evaluations"] == 517);
  Instance opt(Cpso());
  opt.Start(params, box);
  const Outcome pieces = Drive(opt, box, GroupedBowl, 5, /*split_tells=*/true);
  CHECK(pieces.evaluations == 517);
  CHECK(SameBits(whole, pieces));
  CHECK(whole.report == pieces.report);
  box.seed = 32;
  CHECK_FALSE(SameBits(whole, Minimise(Cpso(), params, box, GroupedBowl)));
}

TEST_CASE("cpso plugin: decentralised mode runs the groups in turn and evaluates the join") {
  Box box = GroupedBox();
  const Outcome r = Minimise(Cpso(), R"({"swarm_size": 8, "generations": 20, "mode": "decentralised"})",
                             box, GroupedBowl);
  CHECK(r.evaluations == 3 * 20 * 8 + 1);
  CHECK(r.report["mode"] == "decentralised");
  CHECK(r.f == GroupedBowl(r.x.data(), 6));  // the joined vector, evaluated once
  REQUIRE(r.report["history"].size() == 4);
  for (int k = 0; k < 3; ++k) CHECK(r.report["swarms"][k]["history"].size() == 20);
  CHECK(r.report["resets"] == 0);
}

TEST_CASE("cpso plugin: integer variables get whole numbers, failures count as worst") {
  Box box = GroupedBox();
  box.is_integer = {1, 0, 0, 1, 0, 0};
  const Outcome r = Minimise(Cpso(), R"({"swarm_size": 10, "generations": 60})", box,
                             [](const double* x, int dim) {  // Drive checks every candidate
                               return x[4] > 2 ? std::numeric_limits<double>::quiet_NaN()
                                               : ShiftedSphere(x, dim);
                             });
  CHECK((r.x[0] == 1.0 || r.x[0] == 2.0));
  CHECK((r.x[3] == -1.0 || r.x[3] == 0.0));
  CHECK(r.x[4] <= 2);
  CHECK(std::isfinite(r.f));
}

TEST_CASE("cpso plugin: bad settings and bad tells are refused") {
  {
    Instance opt(Cpso());
    CHECK(opt.api->configure(opt.handle, R"({"inertia": "exponential", "w_min": 0})") == CICADA_ERROR);
    CHECK(opt.error().find("exponential") != std::string::npos);
  }
  {
    Instance opt(Cpso());
    CHECK(opt.api->configure(opt.handle, R"({"partition": "girvan_newman"})") == CICADA_ERROR);
  }
  Instance opt(Cpso());
  opt.Start(R"({"swarm_size": 4})", GroupedBox());
  std::vector<double> x(4 * 6);
  std::vector<int64_t> ids(4);
  int32_t n = 0;
  REQUIRE(opt.api->ask(opt.handle, 10, x.data(), ids.data(), &n) == CICADA_OK);
  CHECK(n == 4);  // one swarm's generation
  REQUIRE(opt.api->ask(opt.handle, 10, x.data(), ids.data(), &n) == CICADA_OK);
  CHECK(n == 0);  // wait for its tells
  const int64_t stale = 99;
  const double f = 1;
  CHECK(opt.api->tell(opt.handle, 1, &stale, &f, nullptr) == CICADA_ERROR);
  CHECK(opt.error().find("99") != std::string::npos);
}

// -------------------------------------------------------------------------------------- nlopt

TEST_CASE("nlopt plugin: describes itself as sequential") {
  const auto d = nlohmann::json::parse(Nlopt()->describe());
  CHECK(d["name"] == "nlopt");
  CHECK(d["sequential_only"] == true);
  CHECK(d["max_batch"] == 1);
}

TEST_CASE("nlopt plugin: LN_SBPLX minimises a 4-D sphere") {
  Box box(4, -5, 5);
  const Outcome r = Minimise(Nlopt(), R"({"algorithm": "LN_SBPLX", "max_evaluations": 1500})",
                             box, ShiftedSphere);
  CHECK(r.f < 1e-10);
  CHECK(r.x[0] == doctest::Approx(1.5).epsilon(1e-4));
  CHECK(r.evaluations <= 1500);
  CHECK(r.report["evaluations"] == r.evaluations);
  CHECK(r.report["algorithm"] == "LN_SBPLX");
  CHECK(r.report["best"].get<double>() == r.f);
  CHECK(r.report["history"].back()["best"].get<double>() == r.f);
}

TEST_CASE("nlopt plugin: GN_CRS2_LM minimises a 3-D sphere, with a population") {
  Box box(3, -5, 5);
  const Outcome r = Minimise(
      Nlopt(), R"({"algorithm": "GN_CRS2_LM", "max_evaluations": 3000, "population": 30})", box,
      ShiftedSphere);
  CHECK(r.f < 1e-12);
  CHECK(r.evaluations == 3000);
  CHECK(r.report["result"] == "MAXEVAL_REACHED");
}

TEST_CASE("nlopt plugin: the task's budget is met exactly, even where NLopt overshoots") {
  // GN_CRS2_LM and GN_ORIG_DIRECT may evaluate a few points past maxeval on their own.
  for (const char* algorithm : {"GN_CRS2_LM", "GN_ORIG_DIRECT", "LN_SBPLX"}) {
    CAPTURE(algorithm);
    Box box(2, -1, 3);
    box.max_evaluations = 201;
    const std::string params = std::string(R"({"algorithm": ")") + algorithm + "\"}";
    const Outcome r = Minimise(Nlopt(), params, box, ShiftedSphere);
    CHECK(r.evaluations == 201);
    CHECK(r.report["budget"] == 201);
  }
}

TEST_CASE("nlopt plugin: same seed, same bits, another seed, another run") {
  Box box(3, -5, 5);
  const std::string params = R"({"algorithm": "GN_CRS2_LM", "max_evaluations": 400})";
  auto run = [&](uint64_t seed) {
    box.seed = seed;
    return Minimise(Nlopt(), params, box, ShiftedSphere);
  };
  const Outcome a = run(11), b = run(11), c = run(12);
  CHECK(SameBits(a, b));
  CHECK(a.report == b.report);
  CHECK_FALSE(SameBits(a, c));
}

TEST_CASE("nlopt plugin: integer variables are rounded before they are handed out") {
  Box box(2, -4.5, 4.5);
  box.is_integer = {1, 0};
  const Outcome r = Minimise(Nlopt(), R"({"algorithm": "GN_DIRECT_L", "max_evaluations": 600})",
                             box, ShiftedSphere);  // Drive checks every candidate
  CHECK((r.x[0] == 1.0 || r.x[0] == 2.0));
  CHECK(r.x[1] == doctest::Approx(-0.5).epsilon(1e-2));
}

TEST_CASE("nlopt plugin: unusable algorithms are refused by name at configure") {
  auto refusal = [&](const std::string& algorithm) {
    Instance opt(Nlopt());
    const std::string params = R"({"algorithm": ")" + algorithm + "\"}";
    CHECK(opt.api->configure(opt.handle, params.c_str()) == CICADA_ERROR);
    return opt.error();
  };
  const std::string unknown = refusal("GN_WARP_DRIVE");
  CHECK(unknown.find("GN_WARP_DRIVE") != std::string::npos);
  CHECK(unknown.find("LN_SBPLX") != std::string::npos);  // and suggests real ones
  CHECK(refusal("NLOPT_LN_SBPLX").find("prefix") != std::string::npos);
  CHECK(refusal("LD_LBFGS").find("gradients") != std::string::npos);
  CHECK(refusal("GN_MLSL").find("GN_MLSL") != std::string::npos);
}

TEST_CASE("nlopt plugin: destroy in the middle of a run stops the worker") {
  Box box(3, -5, 5);
  const std::string params = R"({"algorithm": "LN_SBPLX", "max_evaluations": 100000})";
  const cicada_optimizer_api* api = Nlopt();
  for (bool outstanding : {false, true}) {
    CAPTURE(outstanding);
    cicada_optimizer h = nullptr;
    REQUIRE(api->create(&kHost, nullptr, &h) == CICADA_OK);
    REQUIRE(api->configure(h, params.c_str()) == CICADA_OK);
    const cicada_problem p = box.Problem();
    REQUIRE(api->init(h, &p) == CICADA_OK);
    std::vector<double> x(3);
    int64_t id = 0;
    int32_t n = 0;
    for (int k = 0; k < 50; ++k) {  // a few evaluations in
      REQUIRE(api->ask(h, 1, x.data(), &id, &n) == CICADA_OK);
      REQUIRE(n == 1);
      const double f = Sphere(x.data(), 3);
      REQUIRE(api->tell(h, 1, &id, &f, nullptr) == CICADA_OK);
    }
    // NLopt now sits in the callback, waiting for a fitness (asked, or not even asked yet).
    if (outstanding) REQUIRE(api->ask(h, 1, x.data(), &id, &n) == CICADA_OK);
    CHECK_FALSE(api->is_done(h));
    CHECK(ReturnsInTime([api, h] { api->destroy(h); }));
  }
}

TEST_CASE("nlopt plugin: reset in the middle of a run, then a full run") {
  Box box(2, -5, 5);
  Instance opt(Nlopt());
  opt.Start(R"({"algorithm": "LN_COBYLA", "max_evaluations": 500})", box);
  std::vector<double> x(2);
  int64_t id = 0;
  int32_t n = 0;
  REQUIRE(opt.api->ask(opt.handle, 1, x.data(), &id, &n) == CICADA_OK);
  REQUIRE(n == 1);
  CHECK(opt.api->ask(opt.handle, 1, x.data(), &id, &n) == CICADA_OK);
  CHECK(n == 0);  // one at a time: wait for the tell
  CHECK(ReturnsInTime([&] { REQUIRE(opt.api->reset(opt.handle) == CICADA_OK); }));
  const cicada_problem p = box.Problem();
  REQUIRE(opt.api->init(opt.handle, &p) == CICADA_OK);
  const Outcome r = Drive(opt, box, ShiftedSphere, 4);
  CHECK(r.f < 1e-8);
  CHECK(r.evaluations <= 500);
}

TEST_CASE("nlopt plugin: a tell for the wrong id is refused") {
  Box box(2, -1, 1);
  Instance opt(Nlopt());
  opt.Start(R"({"algorithm": "LN_SBPLX"})", box);
  std::vector<double> x(2);
  int64_t id = 0;
  int32_t n = 0;
  REQUIRE(opt.api->ask(opt.handle, 1, x.data(), &id, &n) == CICADA_OK);
  const int64_t wrong = id + 1;
  const double f = 0;
  CHECK(opt.api->tell(opt.handle, 1, &wrong, &f, nullptr) == CICADA_ERROR);
  CHECK(opt.error().find(std::to_string(wrong)) != std::string::npos);
}
