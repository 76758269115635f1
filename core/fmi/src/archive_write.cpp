#include "cicada/fmi/archive_write.hpp"

#include <sys/stat.h>
#include <unistd.h>
#include <zip.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "cicada/fmi/fmu_error.hpp"

namespace cicada::fmi {

namespace {

// libzip copies a buffer source only at zip_close: the entries' strings outlive the archive.
void AddEntry(zip_t* z, const ArchiveEntry& e, const std::string& archive) {
  zip_source_t* src = e.source_file.empty() ? zip_source_buffer(z, e.content.data(), e.content.size(), 0)
                                            : zip_source_file(z, e.source_file.c_str(), 0, -1);
  if (!src) throw FmuError(archive + ": cannot read " + (e.source_file.empty() ? e.name : e.source_file) + ": " + zip_strerror(z));
  if (zip_file_add(z, e.name.c_str(), src, ZIP_FL_ENC_UTF_8 | ZIP_FL_OVERWRITE) < 0) {
    zip_source_free(src);
    throw FmuError(archive + ": cannot add " + e.name + ": " + zip_strerror(z));
  }
}

// A temporary file in the target's folder (so the rename stays on one file system).
std::string TemporaryBeside(const std::string& archive) {
  const std::filesystem::path target(archive);
  const std::filesystem::path folder = target.has_parent_path() ? target.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw FmuError(archive + ": the folder " + folder.string() + " does not exist");
  std::string temp = (folder / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = mkstemp(temp.data());
  if (fd < 0) throw FmuError(archive + ": cannot write in " + folder.string() + " (" + std::strerror(errno) + ")");
  close(fd);
  return temp;
}

}  // namespace

void WriteArchive(const std::string& archive, const std::vector<ArchiveEntry>& entries) {
  const std::string temp = TemporaryBeside(archive);
  int error = 0;
  zip_t* z = zip_open(temp.c_str(), ZIP_TRUNCATE, &error);
  if (!z) {
    std::remove(temp.c_str());
    throw FmuError(archive + ": cannot create the archive (libzip error " + std::to_string(error) + ")");
  }
  try {
    for (const ArchiveEntry& e : entries) AddEntry(z, e, archive);
  } catch (...) {
    zip_discard(z);
    std::remove(temp.c_str());
    throw;
  }
  if (zip_close(z) != 0) {
    const std::string why = zip_strerror(z);
    zip_discard(z);
    std::remove(temp.c_str());
    throw FmuError(archive + ": cannot write the archive: " + why);
  }
  // mkstemp made the file private; an FMU is an ordinary readable file. (Not umask(): it is
  // process-wide, and reading it means setting it.)
  chmod(temp.c_str(), 0644);
  if (std::rename(temp.c_str(), archive.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(temp.c_str());
    throw FmuError(archive + ": cannot put the archive in place (" + why + ")");
  }
}

}  // namespace cicada::fmi
