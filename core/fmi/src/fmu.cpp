#include "cicada/fmi/fmu.hpp"

#include <fstream>
#include <mutex>
#include <sstream>

#include "cicada/fmi/fmu_error.hpp"

namespace fs = std::filesystem;

namespace cicada::fmi {

struct Fmu::State {
  std::string name;
  fs::path folder;
  std::shared_ptr<CacheLease> lease;  // the cache keeps the folder while this FMU is open
  ModelDescription description;
  mutable std::mutex mutex;  // guards the libraries, opened on first use
  mutable std::shared_ptr<FmuLibrary> libraries[2];
};

Fmu Fmu::Open(const fs::path& archive, const OpenOptions& options) {
  const fs::path root = options.cache_root.empty() ? DefaultCacheRoot() : options.cache_root;
  const UnpackedArchive unpacked = UnpackArchive(archive, root, options.limits);
  const fs::path md_file = unpacked.folder / "modelDescription.xml";
  std::ifstream in(md_file, std::ios::binary);
  std::ostringstream text;
  if (in.is_open()) text << in.rdbuf();
  if (!in.is_open() || in.bad()) throw FmuError(archive.string() + ": modelDescription.xml cannot be read");
  auto state = std::make_shared<State>();
  state->name = archive.filename().string();
  state->folder = unpacked.folder;
  state->lease = unpacked.lease;
  state->description = ParseModelDescription(text.str(), archive.string() + ": modelDescription.xml");
  Fmu fmu;
  fmu.state_ = std::move(state);
  return fmu;
}

const ModelDescription& Fmu::description() const { return state_->description; }
const fs::path& Fmu::folder() const { return state_->folder; }
const std::string& Fmu::name() const { return state_->name; }

bool Fmu::Has(Interface i) const {
  const ModelDescription& md = state_->description;
  return i == Interface::model_exchange ? md.model_exchange.has_value() : md.co_simulation.has_value();
}

const InterfaceInfo& Fmu::Info(Interface i) const {
  if (!Has(i)) throw FmuError(state_->name + ": has no " + InterfaceName(i) + " interface");
  const ModelDescription& md = state_->description;
  return i == Interface::model_exchange ? *md.model_exchange : *md.co_simulation;
}

std::shared_ptr<FmuLibrary> Fmu::Library(Interface i) const {
  const InterfaceInfo& inf = Info(i);
  std::lock_guard<std::mutex> lock(state_->mutex);
  auto& lib = state_->libraries[static_cast<int>(i)];
  if (!lib) lib = FmuLibrary::Open(state_->folder, state_->description.version, inf.model_identifier, state_->name);
  return lib;
}

const char* InterfaceName(Interface i) {
  return i == Interface::model_exchange ? "model exchange" : "co-simulation";
}

}  // namespace cicada::fmi
