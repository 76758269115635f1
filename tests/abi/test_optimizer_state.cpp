// The optional save_state / load_state entries (optimizer.h 1.1) through the raw C table: found
// by struct_size, NULL where an optimizer cannot save (nlopt), the buffer protocol and statuses,
// and a state loaded into a fresh instance continues bit for bit as the saved one does.
#include <doctest/doctest.h>

#include <dlfcn.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "cicada/abi.h"
#include "cicada/optimizer.h"

namespace {

const cicada_host_info kHost = {sizeof(cicada_host_info), CICADA_ABI_VERSION, CICADA_ABI_VERSION,
                                0, nullptr, nullptr};

const cicada_optimizer_api* Load(const std::string& file, const char* name) {
  static std::map<std::string, cicada_plugin_info> loaded;
  auto it = loaded.find(file);
  if (it == loaded.end()) {
    void* lib = dlopen((std::string(CICADA_PLUGIN_DIR) + "/" + file).c_str(), RTLD_NOW | RTLD_LOCAL);
    REQUIRE(lib != nullptr);
    auto entry = reinterpret_cast<cicada_plugin_entry_fn>(dlsym(lib, CICADA_PLUGIN_ENTRY_SYMBOL));
    REQUIRE(static_cast<bool>(entry));
    cicada_plugin_info info{};
    info.struct_size = sizeof info;
    info.abi_version = CICADA_ABI_VERSION;
    REQUIRE(entry(&kHost, &info) == CICADA_OK);
    it = loaded.emplace(file, info).first;
  }
  for (int i = 0; i < it->second.n_optimizers; ++i)
    if (std::strcmp(it->second.optimizers[i]->name, name) == 0) return it->second.optimizers[i];
  FAIL("no optimizer " << name);
  return nullptr;
}

struct Handle {
  const cicada_optimizer_api* api;
  cicada_optimizer h = nullptr;
  explicit Handle(const cicada_optimizer_api* a) : api(a) { REQUIRE(api->create(&kHost, nullptr, &h) == CICADA_OK); }
  ~Handle() { api->destroy(h); }
  std::string error() const { return api->last_error(h); }
};

// Four variables in two groups (CPSO: two swarms), a fixed seed, a budget that ends a batch short.
struct Problem {
  std::vector<double> lower = {-3, -3, -3, -3}, upper = {3, 3, 3, 3};
  std::vector<int32_t> is_integer = {0, 0, 0, 1}, group_id = {0, 0, 1, 1};
  cicada_problem Get(int dim = 4) const {
    cicada_problem p{};
    p.struct_size = sizeof p;
    p.abi_version = CICADA_ABI_VERSION;
    p.dim = dim;
    p.n_groups = 2;
    p.lower = lower.data();
    p.upper = upper.data();
    p.is_integer = is_integer.data();
    p.group_id = group_id.data();
    p.seed = 42;
    p.max_evaluations = 173;
    return p;
  }
};

double Shifted(const double* x) {
  double s = 0;
  for (int j = 0; j < 4; ++j) s += (x[j] - 0.3 * (j + 1)) * (x[j] - 0.3 * (j + 1));
  return s;
}

// Asks up to max_n candidates and tells them all; appends every asked value and id to `trace`.
// Returns how many were asked (0 when done).
int Batch(Handle& o, int max_n, std::vector<double>& trace) {
  std::vector<double> x(static_cast<size_t>(max_n) * 4), f(max_n);
  std::vector<int64_t> ids(max_n);
  int32_t n = 0;
  REQUIRE(o.api->ask(o.h, max_n, x.data(), ids.data(), &n) == CICADA_OK);
  for (int k = 0; k < n; ++k) {
    f[k] = Shifted(&x[static_cast<size_t>(k) * 4]);
    trace.insert(trace.end(), x.begin() + 4 * k, x.begin() + 4 * k + 4);
    trace.push_back(static_cast<double>(ids[k]));
  }
  if (n > 0) REQUIRE(o.api->tell(o.h, n, ids.data(), f.data(), nullptr) == CICADA_OK);
  return n;
}

// The rest of the run; then the recommendation and the report.
std::vector<double> Finish(Handle& o, std::string& report) {
  std::vector<double> trace;
  while (!o.api->is_done(o.h) && Batch(o, 7, trace) > 0) {
  }
  double x[4], f = 0;
  REQUIRE(o.api->recommend(o.h, x, &f) == CICADA_OK);
  trace.insert(trace.end(), x, x + 4);
  trace.push_back(f);
  report = o.api->report(o.h);
  return trace;
}

std::string Save(Handle& o) {
  int64_t len = -1;
  REQUIRE(o.api->save_state(o.h, nullptr, 0, &len) == CICADA_OK);  // a size query
  REQUIRE(len > 0);
  std::vector<uint8_t> small(static_cast<size_t>(len - 1));
  int64_t len2 = -1;
  CHECK(o.api->save_state(o.h, small.data(), len - 1, &len2) == CICADA_DISCARD);  // too small
  CHECK(len2 == len);
  std::vector<uint8_t> buf(static_cast<size_t>(len));
  REQUIRE(o.api->save_state(o.h, buf.data(), len, &len2) == CICADA_OK);
  CHECK(len2 == len);
  return std::string(buf.begin(), buf.end());
}

void CheckResumesBitForBit(const cicada_optimizer_api* api, const std::string& params) {
  INFO(api->name);
  REQUIRE(CICADA_HAS_FIELD(api, cicada_optimizer_api, save_state));
  REQUIRE(CICADA_HAS_FIELD(api, cicada_optimizer_api, load_state));
  REQUIRE(static_cast<bool>(api->save_state));
  REQUIRE(static_cast<bool>(api->load_state));
  const Problem pb;
  const cicada_problem p = pb.Get();

  int64_t len = -1;
  {
    Handle created(api);
    CHECK(api->save_state(created.h, nullptr, 0, &len) == CICADA_ERROR);  // CREATED: call order
    CHECK(created.error().find("call order") != std::string::npos);
  }
  Handle a(api);
  REQUIRE(api->configure(a.h, params.c_str()) == CICADA_OK);
  REQUIRE(api->init(a.h, &p) == CICADA_OK);
  std::vector<double> before;
  for (int b = 0; b < 5; ++b) REQUIRE(Batch(a, 7, before) > 0);  // batches of 7: mid-generation too

  // Candidates outstanding: nothing is written, the state is unchanged.
  std::vector<double> x(8), f(2);
  std::vector<int64_t> ids(2);
  int32_t n = 0;
  REQUIRE(api->ask(a.h, 2, x.data(), ids.data(), &n) == CICADA_OK);
  REQUIRE(n == 2);
  CHECK(api->save_state(a.h, nullptr, 0, &len) == CICADA_DISCARD);
  CHECK(len == 0);
  CHECK(a.error().find("not told") != std::string::npos);
  f[0] = Shifted(&x[0]), f[1] = Shifted(&x[4]);
  REQUIRE(api->tell(a.h, 2, ids.data(), f.data(), nullptr) == CICADA_OK);

  const std::string state = Save(a);
  std::string report_a, report_b;
  const std::vector<double> rest_a = Finish(a, report_a);
  REQUIRE(rest_a.size() > 5);

  Handle b(api);
  REQUIRE(api->configure(b.h, params.c_str()) == CICADA_OK);
  REQUIRE(api->init(b.h, &p) == CICADA_OK);
  REQUIRE(api->load_state(b.h, reinterpret_cast<const uint8_t*>(state.data()), static_cast<int64_t>(state.size())) == CICADA_OK);
  const std::vector<double> rest_b = Finish(b, report_b);
  REQUIRE(rest_b.size() == rest_a.size());
  CHECK(std::memcmp(rest_a.data(), rest_b.data(), sizeof(double) * rest_a.size()) == 0);
  CHECK(report_a == report_b);

  // A damaged state, or one for another problem, is refused with ERROR.
  for (const std::string& bad : {state.substr(0, state.size() / 2), std::string("not a state")}) {
    Handle c(api);
    REQUIRE(api->configure(c.h, params.c_str()) == CICADA_OK);
    REQUIRE(api->init(c.h, &p) == CICADA_OK);
    CHECK(api->load_state(c.h, reinterpret_cast<const uint8_t*>(bad.data()), static_cast<int64_t>(bad.size())) == CICADA_ERROR);
    CHECK_FALSE(c.error().empty());
  }
  Handle d(api);
  const cicada_problem three = pb.Get(3);
  REQUIRE(api->configure(d.h, params.c_str()) == CICADA_OK);
  REQUIRE(api->init(d.h, &three) == CICADA_OK);
  CHECK(api->load_state(d.h, reinterpret_cast<const uint8_t*>(state.data()), static_cast<int64_t>(state.size())) == CICADA_ERROR);
}

}  // namespace

TEST_CASE("save_state / load_state: pso resumes bit for bit (adaptive inertia)") {
  CheckResumesBitForBit(Load("cicada_pso.so", "pso"), R"({"swarm_size": 10, "generations": 30, "inertia": "adaptive"})");
}

TEST_CASE("save_state / load_state: cpso resumes bit for bit (stagnation resets on)") {
  CheckResumesBitForBit(Load("cicada_cpso.so", "cpso"),
                        R"({"swarm_size": 6, "generations": 30, "epsilon": 0.5, "inertia": "adaptive"})");
}

TEST_CASE("save_state / load_state: ga resumes bit for bit") {
  CheckResumesBitForBit(Load("cicada_ga.so", "ga"), R"({"population_size": 12, "generations": 30})");
}

TEST_CASE("save_state / load_state: an optimizer that cannot save has the fields, set to NULL") {
  const cicada_optimizer_api* api = Load("cicada_nlopt.so", "nlopt");
  REQUIRE(CICADA_HAS_FIELD(api, cicada_optimizer_api, load_state));
  CHECK_FALSE(static_cast<bool>(api->save_state));
  CHECK_FALSE(static_cast<bool>(api->load_state));
}
