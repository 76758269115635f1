// cicada/plugin.hpp — everything a plugin author includes, and the one export line:
//
//   #include <cicada/plugin.hpp>
//   class Narx : public cicada::Plant { ... };
//   CICADA_PLUGIN("narx", Narx)          // plugin name, then every component class
//
// The macro defines the library's only exported symbol, cicada_plugin_entry, which negotiates the
// ABI version with the host and hands over the component tables. It answers the newest version
// both sides speak (cicada_abi_choose in abi.h): this SDK's own, or the host's newest when the
// host is older (an older minor reads only the fields it knows). It refuses, with a message, a
// host that accepts nothing from 1.0 to this SDK's version (a newer minimum, another major).
#pragma once

#include <cstdio>
#include <exception>
#include <type_traits>

#include "cicada/block.hpp"
#include "cicada/optimizer.hpp"

namespace cicada::detail {

template <class T> struct TypeTag { using type = T; };

template <class... Ts>
cicada_status PluginEntry(const char* plugin_name, const cicada_host_info* host,
                          cicada_plugin_info* info) {
  if (!host || !info || !CICADA_HAS_FIELD(info, cicada_plugin_info, optimizers)) return CICADA_FATAL;
  static char refusal[256];
  auto refuse = [&] {
    if (CICADA_HAS_FIELD(info, cicada_plugin_info, message)) info->message = refusal;
    return CICADA_FATAL;
  };
  // Read only what the host's struct holds: every 1.0 field up to the logger (abi.h's rule).
  if (!CICADA_HAS_FIELD(host, cicada_host_info, log)) {
    std::snprintf(refusal, sizeof refusal, "plugin '%s': the host's cicada_host_info holds %u bytes, "
                  "fewer than ABI 1.0's fields up to log", plugin_name, host->struct_size);
    return refuse();
  }
  // The newest version both sides speak, within the host's [min, max] (older minors included).
  const uint32_t chosen = cicada_abi_choose(host->abi_min_version, host->abi_version);
  if (chosen == 0) {
    std::snprintf(refusal, sizeof refusal,
                  "plugin '%s' speaks ABI %u.0 to %u.%u; the host accepts %u.%u to %u.%u", plugin_name,
                  unsigned{CICADA_ABI_MAJOR}, unsigned{CICADA_ABI_MAJOR}, unsigned{CICADA_ABI_MINOR},
                  CICADA_ABI_MAJOR_OF(host->abi_min_version), CICADA_ABI_MINOR_OF(host->abi_min_version),
                  CICADA_ABI_MAJOR_OF(host->abi_version), CICADA_ABI_MINOR_OF(host->abi_version));
    return refuse();
  }
  static const cicada_block_api* blocks[sizeof...(Ts) + 1];  // + 1: no zero-length arrays
  static const cicada_optimizer_api* optimizers[sizeof...(Ts) + 1];
  int nb = 0, no = 0;
  auto add = [&](auto tag) {
    using T = typename decltype(tag)::type;
    if constexpr (std::is_base_of_v<Optimizer, T>) optimizers[no++] = OptimizerTable<T>::Api();
    else blocks[nb++] = BlockTable<T>::Api();
  };
  // A Declare() that throws (a parameter declared twice, a bad bound) refuses the library with
  // its message, instead of throwing across the C boundary into the host.
  try {
    (add(TypeTag<Ts>{}), ...);
  } catch (const std::exception& e) {
    std::snprintf(refusal, sizeof refusal, "plugin '%s': a component's Declare() failed: %s", plugin_name, e.what());
    return refuse();
  } catch (...) {
    std::snprintf(refusal, sizeof refusal, "plugin '%s': a component's Declare() failed", plugin_name);
    return refuse();
  }
  info->abi_version = chosen;  // the tables stay this SDK's: an older host reads its fields only
  info->plugin_name = plugin_name;
  info->n_blocks = nb;
  info->n_optimizers = no;
  info->blocks = blocks;
  info->optimizers = optimizers;
  return CICADA_OK;
}

}  // namespace cicada::detail

#define CICADA_PLUGIN(plugin_name, ...)                                                     \
  extern "C" CICADA_EXPORT cicada_status cicada_plugin_entry(const cicada_host_info* host, \
                                                             cicada_plugin_info* info) {   \
    return ::cicada::detail::PluginEntry<__VA_ARGS__>(plugin_name, host, info);             \
  }
