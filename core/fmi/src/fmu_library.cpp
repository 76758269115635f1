// dlopen with RTLD_LOCAL: two FMUs export the same fmi2* names, and each must keep its own.
#include "cicada/fmi/fmu_library.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <system_error>
#include <vector>

#include "cicada/fmi/fmu_error.hpp"

namespace fs = std::filesystem;

namespace cicada::fmi {
namespace {

std::string PlatformsIn(const fs::path& binaries) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(binaries, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_directory(ec)) names.push_back(it->path().filename().string());
  std::sort(names.begin(), names.end());
  if (names.empty()) return "none";
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

const char* PlatformFolder(FmiVersion version) {
  return version == FmiVersion::fmi2 ? "linux64" : "x86_64-linux";
}

std::shared_ptr<FmuLibrary> FmuLibrary::Open(const fs::path& folder, FmiVersion version,
                                             const std::string& model_identifier,
                                             const std::string& fmu_name) {
  const fs::path so = folder / "binaries" / PlatformFolder(version) / (model_identifier + ".so");
  std::error_code ec;
  if (!fs::is_regular_file(so, ec))
    throw FmuError(fmu_name + ": no binary for this platform (binaries/" + PlatformFolder(version) +
                   "/" + model_identifier + ".so); the archive has binaries for: " +
                   PlatformsIn(folder / "binaries"));
  void* handle = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw FmuError(fmu_name + ": its binary " + so.filename().string() + " cannot be loaded (" +
                   (why ? why : "dlopen failed") + ")");
  }
  return std::shared_ptr<FmuLibrary>(new FmuLibrary(handle, so, fmu_name));
}

FmuLibrary::FmuLibrary(void* handle, fs::path path, std::string fmu_name)
    : handle_(handle), path_(std::move(path)), fmu_name_(std::move(fmu_name)) {}

FmuLibrary::~FmuLibrary() { dlclose(handle_); }

void* FmuLibrary::Function(const char* name) const {
  void* f = dlsym(handle_, name);
  if (!f)
    throw FmuError(fmu_name_ + ": its binary " + path_.filename().string() +
                   " lacks the FMI function " + name);
  return f;
}

}  // namespace cicada::fmi
