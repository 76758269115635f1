#pragma once
// What the fmu plugin's tests share: the plugin (and the native cstr, to compare with) loaded
// through their C entry points, and one block driven through its table. The FMU cache is the test
// process's XDG_CACHE_HOME (set by tests/CMakeLists.txt), never the user's.
#include <dlfcn.h>
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "../fmi/fmu_fixtures.hpp"
#include "cicada/block.h"

namespace fmu_plugin_test {

using nlohmann::json;
using fmi_test::fs::path;

inline const cicada_block_api* load(const std::string& library, const std::string& block) {
  static const cicada_host_info host = {sizeof(cicada_host_info), CICADA_ABI_VERSION, CICADA_ABI_VERSION, 0,
                                        nullptr, nullptr};
  const std::string file = std::string(CICADA_PLUGIN_DIR) + "/cicada_" + library + ".so";
  void* h = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);  // kept open for the process
  if (!h) throw std::runtime_error("test: cannot load " + file);
  auto entry = reinterpret_cast<cicada_plugin_entry_fn>(dlsym(h, CICADA_PLUGIN_ENTRY_SYMBOL));
  cicada_plugin_info info{};
  info.struct_size = sizeof info;
  info.abi_version = CICADA_ABI_VERSION;
  if (!entry || entry(&host, &info) != CICADA_OK) throw std::runtime_error("test: " + file + " refused");
  for (int i = 0; i < info.n_blocks; ++i)
    if (block == info.blocks[i]->name) return info.blocks[i];
  throw std::runtime_error("test: no block " + block + " in " + file);
}

inline const cicada_block_api* fmu_api() {
  static const cicada_block_api* api = load("fmu", "fmu");
  return api;
}
inline const cicada_block_api* cstr_api() {
  static const cicada_block_api* api = load("cstr", "cstr");
  return api;
}

inline std::string test_fmu(const std::string& name) { return fmi_test::test_fmu(name).string(); }
// A Reference FMU's path, or "" (the caller skips) when ../shared/fmus is absent.
inline std::string reference(int version, const std::string& model) {
  return fmi_test::reference_fmu(version, model).string();
}

// One block instance, created and destroyed with the test.
struct Block {
  const cicada_block_api* api;
  cicada_block b = nullptr;
  int nx = 0, nu = 0, ny = 0;
  explicit Block(const cicada_block_api* a) : api(a) { REQUIRE(api->create(nullptr, nullptr, &b) == CICADA_OK); }
  ~Block() { api->destroy(b); }
  Block(const Block&) = delete;
  Block& operator=(const Block&) = delete;

  cicada_status configure(const json& params) { return api->configure(b, params.dump().c_str()); }
  json descriptor() const {
    const char* d = api->configured_descriptor ? api->configured_descriptor(b) : nullptr;
    return d ? json::parse(d) : json();
  }
  std::string error() const { return api->last_error(b); }
  // Configures (REQUIRE OK) and reads the sizes from the configured descriptor.
  void configure_ok(const json& params) {
    REQUIRE_MESSAGE(configure(params) == CICADA_OK, error());
    const json d = descriptor();
    nx = d.at("states").get<int>();
    nu = static_cast<int>(d.at("inputs").size());
    ny = static_cast<int>(d.at("outputs").size());
  }
  cicada_status init(double t0, std::vector<double>& x0) {
    x0.assign(static_cast<std::size_t>(nx), 0.0);
    return api->init(b, t0, x0.data(), nx);
  }
  cicada_status output(double t, const std::vector<double>& x, const std::vector<double>& u, std::vector<double>& y) {
    y.assign(static_cast<std::size_t>(ny), 0.0);
    return api->output(b, t, x.data(), nx, u.data(), nu, y.data(), ny);
  }
  cicada_status derivatives(double t, const std::vector<double>& x, const std::vector<double>& u, std::vector<double>& dx) {
    dx.assign(static_cast<std::size_t>(nx), 0.0);
    return api->derivatives(b, t, x.data(), nx, u.data(), nu, dx.data());
  }
  cicada_status update(double t, const std::vector<double>& u) { return api->update(b, t, u.data(), nu); }
  cicada_status set(int slot, double v) { return api->set_parameters(b, 1, &slot, &v); }
};

// The slot of a parameter by name in a descriptor (no vector parameters here).
inline int slot_of(const json& descriptor, const std::string& name) {
  const json& ps = descriptor.at("parameters");
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps[i].at("name") == name) return static_cast<int>(i);
  throw std::runtime_error("test: no parameter " + name);
}

inline const json& port(const json& descriptor, const char* side, const std::string& name) {
  for (const json& p : descriptor.at(side))
    if (p.at("name") == name) return p;
  throw std::runtime_error("test: no port " + name);
}

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace fmu_plugin_test
