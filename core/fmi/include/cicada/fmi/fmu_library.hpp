#pragma once
// An FMU's binary for this platform, opened with dlopen and closed when the last user lets go.
#include <filesystem>
#include <memory>
#include <string>

#include "cicada/fmi/model_description.hpp"

namespace cicada::fmi {

// The platform folder of binaries/ for a version on this machine: "linux64" (FMI 2) or
// "x86_64-linux" (FMI 3).
const char* PlatformFolder(FmiVersion version);

class FmuLibrary {
 public:
  // Opens <folder>/binaries/<platform>/<model_identifier>.so. Throws FmuError naming `fmu_name`:
  // no binary for this platform (with the platforms the archive has), or dlopen failing.
  static std::shared_ptr<FmuLibrary> Open(const std::filesystem::path& folder, FmiVersion version,
                                          const std::string& model_identifier,
                                          const std::string& fmu_name);
  ~FmuLibrary();
  FmuLibrary(const FmuLibrary&) = delete;
  FmuLibrary& operator=(const FmuLibrary&) = delete;

  // The address of a function the binary exports; throws FmuError naming it if it is missing.
  void* Function(const char* name) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  FmuLibrary(void* handle, std::filesystem::path path, std::string fmu_name);
  void* handle_;
  std::filesystem::path path_;
  std::string fmu_name_;
};

}  // namespace cicada::fmi
