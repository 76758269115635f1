#include "cicada/runtime/configured_shape.hpp"

#include <stdexcept>

#include <boost/filesystem.hpp>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/file_parameter.hpp"
#include "cicada/runtime/graph_builder.hpp"
#include "cicada/runtime/message_text.hpp"
#include "plugins/descriptor_check.hpp"

namespace cicada::runtime {

namespace fs = boost::filesystem;

namespace {

// The probe instance, destroyed on every way out.
struct Probe {
  const cicada_block_api* api;
  cicada_block h = nullptr;
  ~Probe() {
    if (h) api->destroy(h);
  }
};

// The contract of block.h: the configured descriptor is of the same kind and type, and lists every
// parameter of the static one, declared as there (the host sent them at configure).
void CheckAgainstStatic(const Descriptor& configured, const Descriptor& d) {
  if (configured.kind != d.kind)
    throw std::runtime_error("its configured descriptor is of kind '" + configured.kind + "', its static one of kind '" +
                             d.kind + "'");
  for (const ParamInfo& p : d.parameters) {
    const int i = configured.ParamIndex(p.name);
    if (i < 0) throw std::runtime_error("its configured descriptor lacks the static parameter '" + p.name + "'");
    const ParamInfo& q = configured.parameters[i];
    if (q.type != p.type || q.mutability != p.mutability)
      throw std::runtime_error("its configured descriptor declares the static parameter '" + p.name + "' otherwise (" +
                               q.type + ", " + q.mutability + " instead of " + p.type + ", " + p.mutability + ")");
  }
}

}  // namespace

std::shared_ptr<const Descriptor> StaticShape(const BlockFactory& f) {
  return std::shared_ptr<const Descriptor>(std::shared_ptr<const Descriptor>(), &f.descriptor);
}

bool OffersConfiguredShape(const cicada_block_api* api) {
  return CICADA_HAS_FIELD(api, cicada_block_api, configured_descriptor) && api->configured_descriptor;
}

Descriptor ProbeShape(const BlockFactory& f, const Json& static_params, const std::string& log_name) {
  const cicada_block_api* api = f.api;
  if (!OffersConfiguredShape(api)) throw std::runtime_error("its table has no configured_descriptor (ABI 1.5)");
  Probe probe{api};
  void* log_ctx = const_cast<char*>(log_name.c_str());  // the logger names the component
  if (api->create(PluginRegistry::HostInfo(), log_ctx, &probe.h) < 0 || !probe.h) {
    probe.h = nullptr;
    throw std::runtime_error("create failed");
  }
  const std::string params = static_params.dump();
  if (api->configure(probe.h, params.c_str()) < 0)
    throw std::runtime_error("refused its parameters: " + PluginMessage(api->last_error(probe.h)));
  const char* text = api->configured_descriptor(probe.h);
  if (!text) throw std::runtime_error("gave no configured descriptor: " + PluginMessage(api->last_error(probe.h)));
  Descriptor d;
  try {
    d = Descriptor::FromJson(text);
    CheckDescriptor(d, f.descriptor.name.c_str());
    CheckAgainstStatic(d, f.descriptor);
  } catch (const std::exception& e) {
    std::string why = e.what();  // without nlohmann's "[json.exception.parse_error.101] "
    if (!why.empty() && why[0] == '[' && why.find("] ") != std::string::npos) why = why.substr(why.find("] ") + 2);
    throw std::runtime_error("gave a configured descriptor that is not valid: " + PluginMessage(why.c_str()));
  }
  d.shape_configured = false;  // this one is the shape
  return d;
}

std::string ResolveOpenedFile(const std::string& value, const std::string& folder, std::string& why) {
  if (value.empty()) {
    why = "parameter 'file' names no file";
    return "";
  }
  return ResolvePath(value, "file", folder, "parameter 'file'", why);
}

const BlockFactory* OpenerOf(const PluginRegistry& registry, const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  if (ext.empty()) return nullptr;
  for (const BlockFactory& b : registry.blocks())
    for (const std::string& e : b.descriptor.opens)
      if (e == ext) return &b;
  return nullptr;
}

std::shared_ptr<const Descriptor> ShapeOf(const PluginRegistry& registry, const BlockFactory& f, const Json& given,
                                          const std::string& folder) {
  if (!f.descriptor.shape_configured) return StaticShape(f);
  const std::string who = "component type '" + f.descriptor.name + "'";
  Json static_given = Json::object();
  if (given.is_object())
    for (auto it = given.begin(); it != given.end(); ++it)
      if (f.descriptor.ParamIndex(it.key()) >= 0) static_given[it.key()] = it.value();
  const JsonDocument doc = JsonDocument::Parse("{}", "<" + f.descriptor.name + ">");
  std::vector<Diagnostic> errors;
  Json params = ResolveParameters(doc, "", f.descriptor, static_given, errors);
  if (!errors.empty()) throw ConfigError(errors);
  if (!f.descriptor.opens.empty() && params.contains("file") && params["file"].is_string()) {
    std::string why;
    const std::string file = ResolveOpenedFile(params["file"].get<std::string>(), folder, why);
    if (file.empty()) throw ConfigError(who + ", " + why);
    params["file"] = file;
  }
  try {
    return registry.ConfiguredShape(f, params);
  } catch (const std::runtime_error& e) {
    throw ConfigError(who + " " + e.what());
  }
}

Descriptor DescribeFile(const PluginRegistry& registry, const BlockFactory& opener, const std::string& path) {
  return *ShapeOf(registry, opener, Json{{"file", path}}, "");
}

}  // namespace cicada::runtime
