// The entry CICADA_PLUGIN defines (cicada/plugin.hpp), called as a host calls it: the version it
// answers for hosts older, newer and of another major than the SDK, the refusals and their
// messages, and the host struct's size rule (a field counts only if it ends within struct_size).
#include <doctest/doctest.h>

#include <string>

#include "cicada/plugin.hpp"

namespace {
namespace plugin_entry_test {

constexpr uint32_t V(uint32_t major, uint32_t minor) { return (major << 16) | minor; }

class Pass : public cicada::Controller {
 public:
  static constexpr const char* kName = "test_entry_pass";
  static void Declare(cicada::Spec<Pass>& s) {
    s.Input("u");
    s.Output("y").DependsOn({"u"});
  }
  void DoOutput(double, const double*, const double* u, double* y) override {
    y[0] = u[0];
    Log(CICADA_LOG_INFO, "output");
  }
};

struct Answer {
  cicada_status status;
  cicada_plugin_info info;
};

Answer Call(const cicada_host_info& host) {
  Answer a{};
  a.info.struct_size = sizeof a.info;
  a.info.abi_version = host.abi_version;
  a.status = cicada::detail::PluginEntry<Pass>("entry_test", &host, &a.info);
  return a;
}

cicada_host_info Host(uint32_t min, uint32_t max) {
  return cicada_host_info{sizeof(cicada_host_info), max, min, 0, nullptr, nullptr};
}

int log_calls = 0;
void CountLog(void*, int32_t, const char*) { ++log_calls; }

}  // namespace plugin_entry_test
}  // namespace

using namespace plugin_entry_test;

TEST_CASE("plugin entry: answers the newest version both sides speak") {
  REQUIRE(CICADA_ABI_VERSION == V(1, 6));  // the cases below are written for a 1.6 SDK
  struct Case {
    uint32_t min, max, answer;
  };
  const Case cases[] = {
      {V(1, 0), V(1, 6), V(1, 6)},  // the same version
      {V(1, 2), V(1, 9), V(1, 6)},  // a newer minor host that still accepts 1.6
      {V(1, 0), V(1, 2), V(1, 2)},  // an older host: it reads the 1.2 fields of our tables
      {V(1, 0), V(2, 0), V(1, 6)},  // a major-2 host that still accepts 1.x
  };
  for (const Case& c : cases) {
    CAPTURE(c.min);
    CAPTURE(c.max);
    const Answer a = Call(Host(c.min, c.max));
    REQUIRE(a.status == CICADA_OK);
    CHECK(a.info.abi_version == c.answer);
    CHECK(a.info.n_blocks == 1);
    CHECK(a.info.message == nullptr);
  }
}

TEST_CASE("plugin entry: refuses a host that accepts nothing from 1.0 to its version, saying why") {
  struct Case {
    uint32_t min, max;
    const char* message;
  };
  const Case cases[] = {
      {V(1, 7), V(1, 9), "plugin 'entry_test' speaks ABI 1.0 to 1.6; the host accepts 1.7 to 1.9"},
      {V(2, 0), V(2, 3), "plugin 'entry_test' speaks ABI 1.0 to 1.6; the host accepts 2.0 to 2.3"},
      {V(1, 3), V(1, 2), "plugin 'entry_test' speaks ABI 1.0 to 1.6; the host accepts 1.3 to 1.2"},
  };
  for (const Case& c : cases) {
    const Answer a = Call(Host(c.min, c.max));
    CHECK(a.status == CICADA_FATAL);
    REQUIRE(a.info.message != nullptr);
    CHECK(std::string(a.info.message) == c.message);
    CHECK(a.info.n_blocks == 0);
  }
  SUBCASE("the message is written only where the host's plugin_info holds it") {
    cicada_host_info host = Host(V(1, 7), V(1, 9));
    cicada_plugin_info info{};
    info.struct_size = offsetof(cicada_plugin_info, message);
    CHECK(cicada::detail::PluginEntry<Pass>("entry_test", &host, &info) == CICADA_FATAL);
    CHECK(info.message == nullptr);
  }
}

TEST_CASE("plugin entry: a host struct that ends before its logger does is refused") {
  for (uint32_t size : {uint32_t(offsetof(cicada_host_info, log)), uint32_t(offsetof(cicada_host_info, log) + 4)}) {
    CAPTURE(size);
    cicada_host_info host = Host(V(1, 0), V(1, 4));
    host.struct_size = size;
    const Answer a = Call(host);
    CHECK(a.status == CICADA_FATAL);
    REQUIRE(a.info.message != nullptr);
    CHECK(std::string(a.info.message).find("fewer than ABI 1.0's fields up to log") != std::string::npos);
  }
  cicada_host_info host = Host(V(1, 0), V(1, 4));
  host.struct_size = offsetof(cicada_host_info, ext);  // log ends here: enough
  CHECK(Call(host).status == CICADA_OK);
}

TEST_CASE("Component::Log calls the host's logger only when the host struct create() got holds it") {
  const cicada_block_api* api = cicada::BlockTable<Pass>::Api();
  for (bool holds : {true, false}) {
    CAPTURE(holds);
    cicada_host_info host = Host(V(1, 0), V(1, 4));
    host.log = &CountLog;
    if (!holds) host.struct_size = offsetof(cicada_host_info, log);
    cicada_block b = nullptr;
    REQUIRE(api->create(&host, nullptr, &b) == CICADA_OK);
    REQUIRE(api->configure(b, "{}") == CICADA_OK);
    REQUIRE(api->init(b, 0.0, nullptr, 0) == CICADA_OK);
    log_calls = 0;
    const double u = 1.0;
    double y = 0.0;
    REQUIRE(api->output(b, 0.0, nullptr, 0, &u, 1, &y, 1) == CICADA_OK);
    CHECK(log_calls == (holds ? 1 : 0));
    api->destroy(b);
  }
}
