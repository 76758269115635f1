// One component as `cicada plugins --json` and the Python module's plugins() list it: name,
// kind, version, summary, the library it came from, and its parameters (name, type, mutability,
// default, group).
#pragma once

#include <string>

#include "cicada/runtime/plugin_registry.hpp"

namespace cicada::runtime {

Json ComponentSummary(const Descriptor& d, const std::string& library);

// Every block, then every optimizer, of a loaded registry.
Json ComponentList(const PluginRegistry& registry);

// The descriptor `cicada describe NAME` prints; throws ConfigError "unknown component 'NAME'"
// with the nearest name, as the CLI says it. NAME may also be a file that a component opens
// (its descriptor's "opens", e.g. tank.fmu): that component's configured descriptor for it
// (configured_shape.hpp), or ConfigError for a missing file or a refusal.
Descriptor DescribeComponent(const PluginRegistry& registry, const std::string& name);

}  // namespace cicada::runtime
