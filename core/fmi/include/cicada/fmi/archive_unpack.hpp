#pragma once
// Unpacking an FMU (a zip archive) into a private cache folder keyed by the archive's SHA-256:
// <cache root>/<hash>/. Extraction goes to a temporary folder beside it, renamed into place when
// complete, so concurrent processes never see half an archive and the first rename wins.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "cicada/fmi/cache_eviction.hpp"

namespace cicada::fmi {

struct UnpackLimits {
  std::uint64_t max_total_bytes = std::uint64_t{1} << 30;  // uncompressed, all entries together
  std::uint64_t max_entries = 100000;
};

struct UnpackedArchive {
  std::filesystem::path folder;  // holds modelDescription.xml, binaries/, resources/ ...
  std::string sha256;
  std::shared_ptr<CacheLease> lease;  // keep it while the folder is used: eviction skips it
};

// $XDG_CACHE_HOME/cicada/fmu, else $HOME/.cache/cicada/fmu, else <temp>/cicada-fmu-<uid>.
std::filesystem::path DefaultCacheRoot();

// The first unpack into a root in a process also evicts what is stale there (cache_eviction.hpp).
// Throws FmuError naming the archive: not a zip, an entry that would land outside the folder
// (`..`, an absolute path, a symbolic link), more than the limits allow, no modelDescription.xml.
UnpackedArchive UnpackArchive(const std::filesystem::path& archive,
                               const std::filesystem::path& cache_root,
                               const UnpackLimits& limits = {});

}  // namespace cicada::fmi
