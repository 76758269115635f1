// How the SDK's trampolines leave an instance after CICADA_ERROR (abi.h, block.h, optimizer.h):
// unusable until reset, except a refused configure, which leaves it CREATED for another; and a
// reset of an instance no configure has succeeded on goes back to CREATED, never to CONFIGURED.
#include <doctest/doctest.h>

#include <string>

#include "cicada/block.hpp"
#include "cicada/optimizer.hpp"

namespace {
namespace sdk_errors_test {

const cicada_host_info kHost = {sizeof(cicada_host_info), CICADA_ABI_VERSION, CICADA_ABI_VERSION, 0, nullptr, nullptr};

class Gain : public cicada::Controller {
 public:
  static constexpr const char* kName = "test_errors_gain";
  static void Declare(cicada::Spec<Gain>& s) {
    s.Real("k", &Gain::k_, 1.0).Bounds(0, 10);
    s.Input("u");
    s.Output("y").DependsOn({"u"});
  }
  void DoOutput(double, const double*, const double* u, double* y) override { y[0] = k_ * u[0]; }
  double k_ = 1.0;
};

class Fixed : public cicada::Optimizer {
 public:
  static constexpr const char* kName = "test_errors_fixed";
  static void Declare(cicada::Spec<Fixed>& s) { s.Integer("n", &Fixed::n_, 1).Bounds(1, 10); }
  void DoInit(const cicada::Problem&) override {}
  int DoAsk(int, double*, int64_t*) override { return 0; }
  void DoTell(int, const int64_t*, const double*, const int32_t*) override {}
  bool DoIsDone() override { return true; }
  void DoRecommend(double* x, double* f) override { x[0] = 0, f[0] = 0; }
  int n_ = 1;
};

}  // namespace sdk_errors_test
}  // namespace

using namespace sdk_errors_test;

TEST_CASE("sdk block: a refused configure leaves CREATED, to be configured again without reset") {
  const cicada_block_api* api = cicada::BlockTable<Gain>::Api();
  cicada_block b = nullptr;
  REQUIRE(api->create(&kHost, nullptr, &b) == CICADA_OK);
  CHECK(api->configure(b, R"({"k": 20})") == CICADA_ERROR);
  CHECK(std::string(api->last_error(b)).find("outside its bounds") != std::string::npos);
  CHECK(api->configure(b, R"({"k": 2})") == CICADA_OK);
  REQUIRE(api->init(b, 0.0, nullptr, 0) == CICADA_OK);
  const double u = 3.0;
  double y = 0;
  REQUIRE(api->output(b, 0.0, nullptr, 0, &u, 1, &y, 1) == CICADA_OK);
  CHECK(y == 6.0);
  api->destroy(b);
}

TEST_CASE("sdk block: reset after an ERROR in CREATED returns to CREATED, not to an unconfigured CONFIGURED") {
  const cicada_block_api* api = cicada::BlockTable<Gain>::Api();
  cicada_block b = nullptr;
  REQUIRE(api->create(&kHost, nullptr, &b) == CICADA_OK);
  CHECK(api->init(b, 0.0, nullptr, 0) == CICADA_ERROR);  // before configure: call order
  CHECK(std::string(api->last_error(b)).find("call order: init in state created") != std::string::npos);
  CHECK(api->configure(b, "{}") == CICADA_ERROR);  // unusable until reset
  REQUIRE(api->reset(b) == CICADA_OK);
  CHECK(api->init(b, 0.0, nullptr, 0) == CICADA_ERROR);  // still not configured
  CHECK(std::string(api->last_error(b)).find("in state created") != std::string::npos);
  REQUIRE(api->reset(b) == CICADA_OK);
  CHECK(api->configure(b, R"({"k": 4})") == CICADA_OK);
  REQUIRE(api->init(b, 0.0, nullptr, 0) == CICADA_OK);
  SUBCASE("once configured, reset after an ERROR keeps the parameters") {
    const double u = 1.0;
    double y = 0;
    CHECK(api->output(b, 0.0, nullptr, 0, &u, 2, &y, 1) == CICADA_ERROR);  // lengths
    CHECK(api->output(b, 0.0, nullptr, 0, &u, 1, &y, 1) == CICADA_ERROR);  // unusable
    REQUIRE(api->reset(b) == CICADA_OK);
    REQUIRE(api->init(b, 0.0, nullptr, 0) == CICADA_OK);
    REQUIRE(api->output(b, 0.0, nullptr, 0, &u, 1, &y, 1) == CICADA_OK);
    CHECK(y == 4.0);
  }
  api->destroy(b);
}

TEST_CASE("sdk optimizer: the same rules after an ERROR") {
  const cicada_optimizer_api* api = cicada::OptimizerTable<Fixed>::Api();
  cicada_optimizer o = nullptr;
  REQUIRE(api->create(&kHost, nullptr, &o) == CICADA_OK);
  CHECK(api->configure(o, R"({"n": 0})") == CICADA_ERROR);
  CHECK(api->configure(o, R"({"n": 0.5})") == CICADA_ERROR);  // retried without reset
  CHECK(std::string(api->last_error(o)).find("whole number") != std::string::npos);
  double lo = 0, hi = 1;
  cicada_problem p{sizeof p, CICADA_ABI_VERSION, 1, 1, &lo, &hi, nullptr, nullptr, 1, 0};
  CHECK(api->init(o, &p) == CICADA_ERROR);  // call order, from CREATED
  REQUIRE(api->reset(o) == CICADA_OK);
  CHECK(api->init(o, &p) == CICADA_ERROR);  // back in CREATED, not CONFIGURED
  REQUIRE(api->reset(o) == CICADA_OK);
  REQUIRE(api->configure(o, R"({"n": 3})") == CICADA_OK);
  CHECK(api->init(o, &p) == CICADA_OK);
  api->destroy(o);
}
