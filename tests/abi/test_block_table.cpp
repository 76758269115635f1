// The SDK's block trampolines (cicada/block.hpp) driven through the C table they build: the
// optional step and advance entries call what they promise, in that order, and a class that
// declares DoStep gets it called instead of DoOutput + DoUpdate.
#include <doctest/doctest.h>

#include <string>

#include "cicada/block.hpp"

namespace {
namespace block_table_test {

const cicada_host_info kHost = {sizeof(cicada_host_info), CICADA_ABI_VERSION, CICADA_ABI_VERSION,
                                0, nullptr, nullptr};

// A discrete accumulator y = s + u, s += u; records which Do* ran and with which t.
template <class Self>
class RecorderBase : public cicada::Controller {
 public:
  static void Declare(cicada::Spec<Self>& s) {
    s.Real("dt", &Self::dt_, 1.0);
    s.SampleTime("dt");
    s.Input("u");
    s.Output("y").DependsOn({"u"});
  }
  void DoInit(double, double*) override { s_ = 0, calls.clear(); }
  void DoOutput(double t, const double*, const double* u, double* y) override {
    calls += "output(" + std::to_string(static_cast<int>(t)) + ")";
    y[0] = s_ + u[0];
  }
  void DoUpdate(double t, const double* u) override {
    calls += "update(" + std::to_string(static_cast<int>(t)) + ")";
    s_ += u[0];
  }
  std::string calls;
  double dt_ = 1, s_ = 0;
};

class Recorder : public RecorderBase<Recorder> {
 public:
  static constexpr const char* kName = "test_recorder";
};

class RecorderWithStep : public RecorderBase<RecorderWithStep> {
 public:
  static constexpr const char* kName = "test_recorder_step";
  void DoStep(double t, const double* u, double* y) {
    calls += "step(" + std::to_string(static_cast<int>(t)) + ")";
    y[0] = s_ + u[0];
    s_ += u[0];
  }
};

template <class T>
struct Running {
  const cicada_block_api* api = cicada::BlockTable<T>::Api();
  cicada_block b = nullptr;
  Running() {
    REQUIRE(api->create(&kHost, nullptr, &b) == CICADA_OK);
    REQUIRE(api->configure(b, "{}") == CICADA_OK);
    REQUIRE(api->init(b, 0.0, nullptr, 0) == CICADA_OK);
  }
  ~Running() { api->destroy(b); }
  std::string calls() const { return reinterpret_cast<cicada::Instance<T>*>(b)->obj.calls; }
};

}  // namespace block_table_test
}  // namespace

using namespace block_table_test;

TEST_CASE("sdk block table: 1.6 layout, with step and advance filled in, no configured descriptor, no events") {
  const cicada_block_api* api = cicada::BlockTable<Recorder>::Api();
  CHECK(api->abi_version == CICADA_ABI_VERSION);
  CHECK(CICADA_ABI_MINOR_OF(api->abi_version) == 6);
  REQUIRE(CICADA_HAS_FIELD(api, cicada_block_api, configured_descriptor));
  CHECK(!api->configured_descriptor);  // an SDK class's shape is its static descriptor
  REQUIRE(CICADA_HAS_FIELD(api, cicada_block_api, completed_step));
  CHECK(!api->event_sizes);  // a class that declares no event hook has no events: the host sees none
  CHECK(!api->event_indicators);
  CHECK(!api->event);
  CHECK(api->struct_size >= offsetof(cicada_block_api, jacobian_pattern) + sizeof(api->jacobian_pattern));
  CHECK(static_cast<bool>(api->step));
  CHECK(static_cast<bool>(api->advance));
}

TEST_CASE("sdk block table: step is output then update, or the class's own DoStep") {
  const double u = 2.0;
  double y = -1;
  SUBCASE("without DoStep") {
    Running<Recorder> r;
    REQUIRE(r.api->step(r.b, 3.0, &u, 1, &y, 1) == CICADA_OK);
    CHECK(y == 2.0);
    REQUIRE(r.api->step(r.b, 4.0, &u, 1, &y, 1) == CICADA_OK);
    CHECK(y == 4.0);
    CHECK(r.calls() == "output(3)update(3)output(4)update(4)");
  }
  SUBCASE("with DoStep") {
    Running<RecorderWithStep> r;
    REQUIRE(r.api->step(r.b, 3.0, &u, 1, &y, 1) == CICADA_OK);
    REQUIRE(r.api->step(r.b, 4.0, &u, 1, &y, 1) == CICADA_OK);
    CHECK(y == 4.0);
    CHECK(r.calls() == "step(3)step(4)");
    // output and update stay available for the host's other paths
    REQUIRE(r.api->output(r.b, 5.0, nullptr, 0, &u, 1, &y, 1) == CICADA_OK);
    CHECK(y == 6.0);
    CHECK(r.calls() == "step(3)step(4)output(5)");
  }
}

TEST_CASE("sdk block table: advance is update at t, then output at t_next") {
  Running<Recorder> r;
  const double u = 1.5;
  double y = -1;
  REQUIRE(r.api->advance(r.b, 7.0, &u, 1, 8.0, &y, 1) == CICADA_OK);
  CHECK(y == 3.0);  // s = 1.5 after the update, then y = s + u
  CHECK(r.calls() == "update(7)output(8)");
  SUBCASE("wrong lengths and call order are refused like the other entries") {
    CHECK(r.api->advance(r.b, 8.0, &u, 2, 9.0, &y, 1) == CICADA_ERROR);
    CHECK(std::string(r.api->last_error(r.b)).find("advance") != std::string::npos);
  }
}
