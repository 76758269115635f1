// The C++ SDK's optimizer trampolines (optimizer.hpp) against optimizer.h: a successful reset
// clears last_error as the block's does, init refuses NULL bounds cleanly, and NULL is_integer /
// group_id mean "all continuous, one group".
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "cicada/optimizer.hpp"

namespace {
namespace sdk_optimizer_init_test {

const cicada_host_info kHost = {sizeof(cicada_host_info), CICADA_ABI_VERSION, CICADA_ABI_VERSION, 0, nullptr, nullptr};

// Keeps the problem it was given, so a test can see what the trampoline made of the C struct.
class Keeper : public cicada::Optimizer {
 public:
  static constexpr const char* kName = "test_optimizer_init_keeper";
  static void Declare(cicada::Spec<Keeper>&) {}
  void DoInit(const cicada::Problem& p) override { problem_ = p; }
  int DoAsk(int, double*, int64_t*) override { return 0; }
  void DoTell(int, const int64_t*, const double*, const int32_t*) override {}
  bool DoIsDone() override { return true; }
  void DoRecommend(double* x, double* f) override { x[0] = 0, f[0] = 0; }
  cicada::Problem problem_;
};

struct Handle {
  const cicada_optimizer_api* api = cicada::OptimizerTable<Keeper>::Api();
  cicada_optimizer h = nullptr;
  Handle() {
    REQUIRE(api->create(&kHost, nullptr, &h) == CICADA_OK);
    REQUIRE(api->configure(h, "{}") == CICADA_OK);
  }
  ~Handle() { api->destroy(h); }
  std::string error() const { return api->last_error(h); }
  const cicada::Problem& problem() const {
    return reinterpret_cast<cicada::Instance<Keeper>*>(h)->obj.problem_;
  }
};

const std::vector<double> kLower = {-1, -2, -3}, kUpper = {1, 2, 3};

cicada_problem ThreeVariables() {
  cicada_problem p{};
  p.struct_size = sizeof p;
  p.abi_version = CICADA_ABI_VERSION;
  p.dim = 3;
  p.n_groups = 1;
  p.lower = kLower.data();
  p.upper = kUpper.data();
  p.seed = 7;
  return p;
}

}  // namespace sdk_optimizer_init_test
}  // namespace

using namespace sdk_optimizer_init_test;

TEST_CASE("sdk optimizer: a successful reset clears last_error, as the block's reset does") {
  Handle o;
  int32_t n = 0;
  CHECK(o.api->ask(o.h, 0, nullptr, nullptr, &n) == CICADA_ERROR);  // before init
  CHECK(o.error().find("call order: ask in state configured") != std::string::npos);
  REQUIRE(o.api->reset(o.h) == CICADA_OK);
  CHECK(o.error().empty());
  const cicada_problem p = ThreeVariables();
  REQUIRE(o.api->init(o.h, &p) == CICADA_OK);
  CHECK(o.error().empty());
}

TEST_CASE("sdk optimizer: init refuses NULL lower or upper bounds with ERROR and a message") {
  Handle o;
  cicada_problem p = ThreeVariables();
  SUBCASE("lower") { p.lower = nullptr; }
  SUBCASE("upper") { p.upper = nullptr; }
  CHECK(o.api->init(o.h, &p) == CICADA_ERROR);
  CHECK(o.error() == "init: null lower or upper bounds");
  // An ERROR as any other: reset, then a good problem is accepted.
  REQUIRE(o.api->reset(o.h) == CICADA_OK);
  const cicada_problem good = ThreeVariables();
  CHECK(o.api->init(o.h, &good) == CICADA_OK);
  CHECK(o.problem().lower == kLower);
  CHECK(o.problem().upper == kUpper);
}

TEST_CASE("sdk optimizer: NULL is_integer and group_id mean all continuous, all in group 0") {
  Handle o;
  const cicada_problem p = ThreeVariables();  // is_integer and group_id NULL
  REQUIRE(o.api->init(o.h, &p) == CICADA_OK);
  CHECK(o.problem().is_integer == std::vector<int>{0, 0, 0});
  CHECK(o.problem().group_id == std::vector<int>{0, 0, 0});
  CHECK(o.problem().n_groups == 1);
}
