#include "cicada/runtime/plugin_registry.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <mutex>
#include <set>

#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <boost/filesystem.hpp>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/configured_shape.hpp"
#include "plugins/descriptor_check.hpp"

namespace cicada::runtime {

namespace fs = boost::filesystem;

struct LoadedLibrary {
  boost::dll::shared_library lib;
  std::string path;
};

namespace {

// The host's logger: ctx is the component's instance name (a C string owned by the host).
void HostLog(void* ctx, int32_t level, const char* message) {
  static std::mutex m;
  static const char* names[] = {"debug", "info", "warning", "error"};
  const char* lvl = (level >= 0 && level <= 3) ? names[level] : "log";
  std::lock_guard<std::mutex> lock(m);
  std::cerr << "[" << (ctx ? static_cast<const char*>(ctx) : "plugin") << "] " << lvl << ": "
            << (message ? message : "") << "\n";
}

// The dynamic loader's own reason ("file too short", "invalid ELF header") without Boost's wrapping.
std::string LoaderMessage(const std::string& what) {
  const std::string key = "dlerror system message: ";
  size_t at = what.find(key);
  if (at == std::string::npos) return what;
  std::string m = what.substr(at + key.size());
  m = m.substr(0, m.find(')'));
  size_t colon = m.rfind(": ");  // "/path/lib.so: file too short"
  return colon == std::string::npos ? m : m.substr(colon + 2);
}

std::string VersionString(uint32_t v) {
  return std::to_string(CICADA_ABI_MAJOR_OF(v)) + "." + std::to_string(CICADA_ABI_MINOR_OF(v));
}

// A component's descriptor, parsed and checked (descriptor_check.hpp); throws std::runtime_error.
Descriptor CheckedDescriptor(const char* json, const char* name) {
  Descriptor d;
  try {
    d = Descriptor::FromJson(json);
  } catch (const std::exception& e) {
    std::string why = e.what();  // without nlohmann's "[json.exception.parse_error.101] "
    if (!why.empty() && why[0] == '[' && why.find("] ") != std::string::npos) why = why.substr(why.find("] ") + 2);
    throw std::runtime_error(std::string("component '") + name + "': its descriptor is not valid: " + why);
  }
  CheckDescriptor(d, name);
  return d;
}

// The component tables of a plugin that answered its entry call, every one checked before any is
// kept (a table that would crash or mislead a later command skips the whole library); throws
// ConfigError naming the file and the first fault.
void ReadTables(const cicada_plugin_info& info, const std::string& path, const std::string& canonical,
                std::vector<BlockFactory>& blocks, std::vector<OptimizerFactory>& optimizers) {
  try {
    if (info.n_blocks < 0 || info.n_optimizers < 0)
      throw std::runtime_error("negative component count (" + std::to_string(info.n_blocks) + " blocks, " +
                               std::to_string(info.n_optimizers) + " optimizers)");
    if (info.n_blocks > 0 && !info.blocks)
      throw std::runtime_error(std::to_string(info.n_blocks) + " block(s) announced, but the block list is NULL");
    if (info.n_optimizers > 0 && !info.optimizers)
      throw std::runtime_error(std::to_string(info.n_optimizers) +
                               " optimizer(s) announced, but the optimizer list is NULL");
    for (int i = 0; i < info.n_blocks; ++i) {
      const cicada_block_api* api = info.blocks[i];
      CheckBlockTable(api, i);
      if (CICADA_ABI_MAJOR_OF(api->abi_version) != CICADA_ABI_MAJOR)
        throw std::runtime_error(std::string("component '") + api->name + "' speaks ABI " +
                                 VersionString(api->abi_version) + ", the host " +
                                 VersionString(CICADA_ABI_VERSION));
      blocks.push_back(BlockFactory{api, CheckedDescriptor(api->describe(), api->name), canonical});
      if (blocks.back().descriptor.shape_configured && !OffersConfiguredShape(api))
        throw std::runtime_error(std::string("component '") + api->name + "' says \"shape\": \"configured\" but its "
                                 "table has no configured_descriptor (ABI 1.5)");
    }
    for (int i = 0; i < info.n_optimizers; ++i) {
      const cicada_optimizer_api* api = info.optimizers[i];
      CheckOptimizerTable(api, i);
      if (CICADA_ABI_MAJOR_OF(api->abi_version) != CICADA_ABI_MAJOR)
        throw std::runtime_error(std::string("component '") + api->name + "' speaks ABI " +
                                 VersionString(api->abi_version) + ", the host " +
                                 VersionString(CICADA_ABI_VERSION));
      optimizers.push_back(OptimizerFactory{api, CheckedDescriptor(api->describe(), api->name), canonical});
    }
    std::set<std::string> names;  // within one library (across libraries: Register's clash)
    for (auto& b : blocks)
      if (!names.insert(b.descriptor.name).second)
        throw std::runtime_error("component '" + b.descriptor.name + "' is exported twice");
    names.clear();
    for (auto& o : optimizers)
      if (!names.insert(o.descriptor.name).second)
        throw std::runtime_error("optimizer '" + o.descriptor.name + "' is exported twice");
  } catch (const std::exception& e) {
    throw ConfigError({Diagnostic{path, 0, 0, std::string("invalid plugin: ") + e.what()}});
  } catch (...) {  // a describe() that throws something else across the C boundary
    throw ConfigError({Diagnostic{path, 0, 0, "invalid plugin: describe() threw"}});
  }
}

}  // namespace

PluginRegistry::PluginRegistry() = default;
PluginRegistry::~PluginRegistry() = default;

const cicada_host_info* PluginRegistry::HostInfo() {
  static const cicada_host_info info = {sizeof(cicada_host_info), CICADA_ABI_VERSION,
                                        (uint32_t)(CICADA_ABI_MAJOR << 16), 0, &HostLog, nullptr};
  return &info;
}

std::string PluginRegistry::BuiltinPluginFolder() {
  fs::path exe = boost::dll::program_location();
  return (exe.parent_path().parent_path() / "lib" / "cicada" / "plugins").string();
}

// What one library offers, checked but not yet registered.
struct PluginRegistry::Opened {
  std::unique_ptr<LoadedLibrary> lib;
  std::vector<BlockFactory> blocks;
  std::vector<OptimizerFactory> optimizers;
};

std::optional<PluginRegistry::Opened> PluginRegistry::Open(const std::string& path) const {
  fs::path p = fs::absolute(path);
  std::string canonical = fs::exists(p) ? fs::canonical(p).string() : p.string();
  if (std::find(loaded_paths_.begin(), loaded_paths_.end(), canonical) != loaded_paths_.end()) return std::nullopt;
  if (!fs::exists(p)) throw ConfigError({Diagnostic{path, 0, 0, "plugin file not found"}});

  Opened o;
  o.lib = std::make_unique<LoadedLibrary>();
  o.lib->path = canonical;
  try {
    o.lib->lib.load(p, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw ConfigError({Diagnostic{path, 0, 0, "cannot load plugin library: " + LoaderMessage(e.what())}});
  }
  if (!o.lib->lib.has(CICADA_PLUGIN_ENTRY_SYMBOL))
    throw ConfigError({Diagnostic{path, 0, 0, "not a cicada plugin: the entry symbol '" +
                                                   std::string(CICADA_PLUGIN_ENTRY_SYMBOL) +
                                                   "' is missing"}});
  auto entry = o.lib->lib.get<cicada_status(const cicada_host_info*, cicada_plugin_info*)>(
      CICADA_PLUGIN_ENTRY_SYMBOL);

  cicada_plugin_info info;
  std::memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  info.abi_version = CICADA_ABI_VERSION;
  cicada_status s = CICADA_FATAL;
  try {  // an entry that throws (a C++ plugin without the SDK's guard) is a refusal, not our crash
    s = entry(HostInfo(), &info);
  } catch (const std::exception& e) {
    throw ConfigError({Diagnostic{path, 0, 0, std::string("plugin refused: its entry threw: ") + e.what()}});
  } catch (...) {
    throw ConfigError({Diagnostic{path, 0, 0, "plugin refused: its entry threw"}});
  }
  if (s < 0) {
    std::string why = info.message ? info.message : "the plugin refused to load";
    throw ConfigError({Diagnostic{path, 0, 0, "plugin refused: " + why + " (host ABI " +
                                                   VersionString(CICADA_ABI_VERSION) + ")"}});
  }
  if (CICADA_ABI_MAJOR_OF(info.abi_version) != CICADA_ABI_MAJOR)
    throw ConfigError({Diagnostic{path, 0, 0, "ABI version mismatch: the plugin speaks " +
                                                   VersionString(info.abi_version) + ", the host " +
                                                   VersionString(CICADA_ABI_VERSION)}});
  // A minor newer than ours: the plugin would rely on fields and rules this host does not have.
  if (CICADA_ABI_MINOR_OF(info.abi_version) > CICADA_ABI_MINOR)
    throw ConfigError({Diagnostic{path, 0, 0, "ABI version mismatch: the plugin chose " +
                                                   VersionString(info.abi_version) + ", newer than the host's " +
                                                   VersionString(CICADA_ABI_VERSION)}});
  ReadTables(info, path, canonical, o.blocks, o.optimizers);
  return o;
}

void PluginRegistry::Register(Opened o, const std::string& path) {
  // A name clash is refused rather than resolved silently by load order.
  for (auto& b : o.blocks)
    if (auto* old = FindBlock(b.descriptor.name))
      throw ConfigError({Diagnostic{path, 0, 0, "component '" + b.descriptor.name +
                                                     "' is already provided by " + old->library}});
  for (auto& op : o.optimizers)
    if (auto* old = FindOptimizer(op.descriptor.name))
      throw ConfigError({Diagnostic{path, 0, 0, "optimizer '" + op.descriptor.name +
                                                     "' is already provided by " + old->library}});
  for (auto& b : o.blocks) blocks_.push_back(std::move(b));
  for (auto& op : o.optimizers) optimizers_.push_back(std::move(op));
  loaded_paths_.push_back(o.lib->path);
  libraries_.push_back(std::move(o.lib));
}

void PluginRegistry::LoadLibrary(const std::string& path) {
  if (auto o = Open(path)) Register(std::move(*o), path);
}

void PluginRegistry::LoadOrSkip(const std::string& path) {
  std::optional<Opened> o;
  try {
    o = Open(path);
  } catch (const ConfigError& e) {
    skipped_.push_back(e.what());
    std::cerr << "warning: skipping " << e.what() << "\n";
    return;
  }
  if (o) Register(std::move(*o), path);
}

std::string PluginRegistry::SkippedNote() const {
  if (skipped_.empty()) return "";
  if (skipped_.size() == 1) return "; a plugin library that may provide it was skipped: " + skipped_[0];
  return "; " + std::to_string(skipped_.size()) + " plugin libraries that may provide it were skipped (see the warnings)";
}

void PluginRegistry::LoadFolder(const std::string& folder) {
  fs::path dir(folder);
  if (!fs::is_directory(dir)) return;
  std::vector<fs::path> files;
  for (auto& e : fs::directory_iterator(dir)) {
    std::string n = e.path().filename().string();
    if (fs::is_regular_file(e.path()) && n.rfind("cicada_", 0) == 0 && e.path().extension() == ".so")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (auto& f : files) LoadOrSkip(f.string());
}

void PluginRegistry::LoadDefault(const std::vector<std::string>& extra_paths) {
  for (auto& p : extra_paths) {
    if (fs::is_directory(p)) LoadFolder(p);
    else LoadLibrary(p);  // named by the config: it is needed
  }
  if (const char* env = std::getenv("CICADA_PLUGIN_PATH")) {
    std::string s = env;
    size_t start = 0;
    while (start <= s.size()) {
      size_t end = s.find(':', start);
      if (end == std::string::npos) end = s.size();
      std::string part = s.substr(start, end - start);
      if (!part.empty()) {
        if (fs::is_directory(part)) LoadFolder(part);
        else LoadOrSkip(part);
      }
      start = end + 1;
    }
  }
  LoadFolder(builtin_folder_.empty() ? BuiltinPluginFolder() : builtin_folder_);
}

void PluginRegistry::Unload() {
  {
    std::lock_guard<std::mutex> lock(shapes_mutex_);
    shapes_.clear();
  }
  blocks_.clear();
  optimizers_.clear();
  loaded_paths_.clear();
  while (!libraries_.empty()) libraries_.pop_back();  // the last loaded first
}

void PluginRegistry::AddNativeBlock(const cicada_block_api* api) {
  if (FindBlock(api->name)) return;
  blocks_.push_back(BlockFactory{api, Descriptor::FromJson(api->describe()), "<built-in>"});
}

std::shared_ptr<const Descriptor> PluginRegistry::ConfiguredShape(const BlockFactory& f, const Json& static_params) const {
  const std::string key = f.library + '\n' + f.descriptor.name + '\n' + static_params.dump();
  std::lock_guard<std::mutex> lock(shapes_mutex_);  // one probe per key, even when asked at once
  auto it = shapes_.find(key);
  if (it != shapes_.end()) return it->second;
  ++probes_made_;
  auto shape = std::make_shared<const Descriptor>(ProbeShape(f, static_params, f.descriptor.name));
  shapes_.emplace(key, shape);
  return shape;
}

int PluginRegistry::probes_made() const {
  std::lock_guard<std::mutex> lock(shapes_mutex_);
  return probes_made_;
}

const BlockFactory* PluginRegistry::FindBlock(const std::string& name) const {
  for (auto& b : blocks_)
    if (b.descriptor.name == name) return &b;
  return nullptr;
}

const OptimizerFactory* PluginRegistry::FindOptimizer(const std::string& name) const {
  for (auto& o : optimizers_)
    if (o.descriptor.name == name) return &o;
  return nullptr;
}

std::vector<std::string> PluginRegistry::BlockNames() const {
  std::vector<std::string> v;
  for (auto& b : blocks_) v.push_back(b.descriptor.name);
  return v;
}

std::vector<std::string> PluginRegistry::OptimizerNames() const {
  std::vector<std::string> v;
  for (auto& o : optimizers_) v.push_back(o.descriptor.name);
  return v;
}

}  // namespace cicada::runtime
