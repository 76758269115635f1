// Finds, loads and checks plugin libraries, and looks components up by name.
//
// Search order: paths named in the config, then CICADA_PLUGIN_PATH (':'-separated), then the
// built-in plugin folder (<executable>/../lib/cicada/plugins). A library is any file named
// cicada_*.so in those folders, or a file path given directly.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <cicada/block.h>
#include <cicada/optimizer.h>

#include "cicada/runtime/descriptor.hpp"

namespace cicada::runtime {

struct LoadedLibrary;  // keeps the shared library mapped

struct BlockFactory {
  const cicada_block_api* api = nullptr;
  Descriptor descriptor;
  std::string library;  // file it came from ("<built-in>" for host-native blocks)
};

struct OptimizerFactory {
  const cicada_optimizer_api* api = nullptr;
  Descriptor descriptor;
  std::string library;
};

class PluginRegistry {
 public:
  PluginRegistry();
  ~PluginRegistry();
  PluginRegistry(const PluginRegistry&) = delete;
  PluginRegistry& operator=(const PluginRegistry&) = delete;

  // Loads one library; throws ConfigError naming the file when it is missing, lacks the entry
  // symbol, or speaks an incompatible ABI.
  void LoadLibrary(const std::string& path);
  // Loads every cicada_*.so in a folder (a missing folder is not an error here). A library that
  // cannot be loaded is skipped with a one-line warning on stderr (one bad file in a folder
  // must not stop every command); a component name provided twice is still refused.
  void LoadFolder(const std::string& folder);
  // The standard search: extra paths, CICADA_PLUGIN_PATH, then the built-in folder. A file the
  // config names is loaded or refused; libraries found otherwise are skipped as in LoadFolder.
  void LoadDefault(const std::vector<std::string>& extra_paths = {});
  // "" when nothing was skipped, else a note for an "unknown component" error saying which
  // library was skipped (it may have provided the name).
  std::string SkippedNote() const;
  const std::vector<std::string>& skipped() const { return skipped_; }  // "path: why" each

  const BlockFactory* FindBlock(const std::string& name) const;
  const OptimizerFactory* FindOptimizer(const std::string& name) const;
  std::vector<std::string> BlockNames() const;
  std::vector<std::string> OptimizerNames() const;
  const std::vector<BlockFactory>& blocks() const { return blocks_; }
  const std::vector<OptimizerFactory>& optimizers() const { return optimizers_; }

  static std::string BuiltinPluginFolder();  // next to the running executable
  // The folder LoadDefault searches last, instead of BuiltinPluginFolder(): for a host that is
  // not the executable (the Python module, run by the interpreter).
  void SetBuiltinFolder(std::string folder) { builtin_folder_ = std::move(folder); }
  static const cicada_host_info* HostInfo();

  // Forgets every component and unloads every library (their static destructors run now): for a
  // host that ends all plugin code before it commits a run's results. Factories found before
  // are dangling afterwards.
  void Unload();

  // Registers a host-native block (not from a library), e.g. the table input of simulate-plant.
  void AddNativeBlock(const cicada_block_api* api);

  // The configured descriptor of a shape-configured component type f (configured_shape.hpp),
  // probed once per set of static parameters and kept until Unload: every graph of an
  // experiment (methods, baselines, each rank's) asks for it. Throws std::runtime_error as
  // ProbeShape; a refusal is not kept. Safe from several threads.
  std::shared_ptr<const Descriptor> ConfiguredShape(const BlockFactory& f, const Json& static_params) const;
  int probes_made() const;  // how many probes ConfiguredShape has made (tests)

 private:
  struct Opened;
  std::optional<Opened> Open(const std::string& path) const;  // throws ConfigError
  void Register(Opened o, const std::string& path);           // throws ConfigError on a clash
  void LoadOrSkip(const std::string& path);

  std::vector<std::unique_ptr<LoadedLibrary>> libraries_;
  std::vector<BlockFactory> blocks_;
  std::vector<OptimizerFactory> optimizers_;
  std::vector<std::string> loaded_paths_;
  std::vector<std::string> skipped_;
  std::string builtin_folder_;  // empty: BuiltinPluginFolder()
  mutable std::mutex shapes_mutex_;
  mutable std::map<std::string, std::shared_ptr<const Descriptor>> shapes_;  // library, type, params
  mutable int probes_made_ = 0;
};

}  // namespace cicada::runtime
