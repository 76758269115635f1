#pragma once
// An opened FMU: unpacked into the cache, its model description read. The binary is loaded on the
// first instance, so an FMU built for another platform can still be described.
#include <filesystem>
#include <memory>
#include <string>

#include "cicada/fmi/archive_unpack.hpp"
#include "cicada/fmi/fmu_library.hpp"
#include "cicada/fmi/model_description.hpp"

namespace cicada::fmi {

enum class Interface { model_exchange, co_simulation };

struct OpenOptions {
  std::filesystem::path cache_root;  // empty: DefaultCacheRoot()
  UnpackLimits limits;
};

class Fmu {
 public:
  // Throws FmuError naming the archive (see UnpackArchive and ParseModelDescription).
  static Fmu Open(const std::filesystem::path& archive, const OpenOptions& options = {});

  const ModelDescription& description() const;
  const std::filesystem::path& folder() const;  // the unpacked archive
  const std::string& name() const;              // the archive's file name, for messages
  bool Has(Interface i) const;
  const InterfaceInfo& Info(Interface i) const;  // throws FmuError if the FMU lacks it
  // The binary of an interface, opened once and shared by all instances (thread-safe).
  std::shared_ptr<FmuLibrary> Library(Interface i) const;

 private:
  struct State;
  std::shared_ptr<State> state_;
};

const char* InterfaceName(Interface i);

}  // namespace cicada::fmi
