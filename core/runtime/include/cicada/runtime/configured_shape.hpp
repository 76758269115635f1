// Components whose shape comes from their configuration (ABI 1.5, block.h configured_descriptor,
// docs/writing-a-plugin.md): the probe that asks one configured instance for its descriptor, and
// the file that such a component's `file` parameter opens.
#pragma once

#include <memory>
#include <string>

#include "cicada/runtime/plugin_registry.hpp"

namespace cicada::runtime {

// f's static descriptor as a shape, shared without ownership (it lives as long as f).
std::shared_ptr<const Descriptor> StaticShape(const BlockFactory& f);

// Does the table hold a configured_descriptor entry (ABI 1.5)?
bool OffersConfiguredShape(const cicada_block_api* api);

// Creates an instance of f, configures it with static_params (the static descriptor's parameters,
// resolved), reads its configured descriptor, parses and checks it, and destroys the instance.
// Throws std::runtime_error with what went wrong, in the plugin's words where it gave some.
Descriptor ProbeShape(const BlockFactory& f, const Json& static_params, const std::string& log_name);

// The value of a `file` parameter resolved against `folder` (the config's; "" is the working
// directory), absolute. "" with `why` set when no such file exists.
std::string ResolveOpenedFile(const std::string& value, const std::string& folder, std::string& why);

// The component type whose descriptor "opens" files named like `path` (by extension), or null.
const BlockFactory* OpenerOf(const PluginRegistry& registry, const std::string& path);

// The shape of component type f given the parameters `given` (a relative file resolved against
// `folder`), as the graph builder decides it, for callers that need it before a graph exists
// (simulate-plant's sample time). Throws ConfigError naming the type.
std::shared_ptr<const Descriptor> ShapeOf(const PluginRegistry& registry, const BlockFactory& f, const Json& given,
                                          const std::string& folder);

// The configured descriptor `cicada describe PATH` prints for an existing file PATH that a
// component opens: that component probed with {"file": PATH} and its other defaults. Throws
// ConfigError (a missing file, a refusal).
Descriptor DescribeFile(const PluginRegistry& registry, const BlockFactory& opener, const std::string& path);

}  // namespace cicada::runtime
