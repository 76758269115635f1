#pragma once
// Writing an FMU archive (cicada export-fmu): a zip of named entries, each a file on disk or
// bytes in memory, written atomically: into a temporary file beside the target, renamed into
// place when complete, so that a failure leaves no half-written archive (and any earlier file
// at the target untouched).
#include <string>
#include <vector>

namespace cicada::fmi {

struct ArchiveEntry {
  std::string name;         // the path inside the archive, e.g. "binaries/linux64/pid.so"
  std::string source_file;  // copied from this file when not empty
  std::string content;      // else these bytes
};

// Throws FmuError naming `archive` and the entry when anything fails.
void WriteArchive(const std::string& archive, const std::vector<ArchiveEntry>& entries);

}  // namespace cicada::fmi
