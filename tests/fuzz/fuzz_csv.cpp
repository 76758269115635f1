// libFuzzer harness for the CSV reader (input tables, identification data). ReadCsv reads a
// path, so the input is written to an in-memory file (memfd) and read through /proc/self/fd.
// Any text is either a table whose every column can be taken, or a ConfigError; anything else
// is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <sys/mman.h>
#include <unistd.h>

#include "cicada/runtime/csv.hpp"
#include "cicada/runtime/diagnostics.hpp"

namespace {

const std::string& InputPath(const uint8_t* data, size_t size) {
  static const int fd = memfd_create("fuzz.csv", 0);
  static const std::string path = "/proc/self/fd/" + std::to_string(fd);
  if (fd < 0 || ftruncate(fd, 0) != 0) std::abort();
  for (size_t done = 0; done < size;) {
    const ssize_t n = pwrite(fd, data + done, size - done, static_cast<off_t>(done));
    if (n <= 0) std::abort();
    done += static_cast<size_t>(n);
  }
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = InputPath(data, size);
  try {
    const cicada::runtime::CsvTable t = cicada::runtime::ReadCsv(path);
    for (size_t c = 0; c < t.header.size(); ++c) (void)t.Column(c);
  } catch (const cicada::runtime::ConfigError&) {
    // a refusal naming file:line:col
  }
  return 0;
}
