// Unpacking with libzip: every entry checked before anything is written (names, links, sizes),
// then streamed to a temporary folder in bounded chunks, counting the bytes actually produced
// (a zip's declared sizes can lie), and renamed into the cache when complete.
#include "cicada/fmi/archive_unpack.hpp"

#include <unistd.h>
#include <zip.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "cicada/fmi/fmu_error.hpp"
#include "cicada/digest/sha256.hpp"

namespace fs = std::filesystem;

namespace cicada::fmi {
namespace {

struct ZipDiscard {
  void operator()(zip_t* z) const { zip_discard(z); }
};
using Zip = std::unique_ptr<zip_t, ZipDiscard>;

Zip OpenZip(const fs::path& archive, const std::string& who) {
  int err = 0;
  zip_t* z = zip_open(archive.c_str(), ZIP_RDONLY, &err);
  if (z) return Zip(z);
  if (err == ZIP_ER_NOZIP) throw FmuError(who + ": not an FMU (not a zip archive)");
  if (err == ZIP_ER_INCONS) throw FmuError(who + ": a damaged zip archive");
  if (err == ZIP_ER_NOENT || err == ZIP_ER_OPEN) throw FmuError(who + ": cannot be opened");
  throw FmuError(who + ": cannot be read as a zip archive");
}

// Why an entry name would unpack outside its folder; empty if it would not.
std::string UnsafeName(const std::string& name) {
  if (name.empty()) return "an empty name";
  if (name[0] == '/' || name[0] == '\\') return "an absolute path";
  if (name.size() > 1 && name[1] == ':') return "a drive letter";
  std::size_t begin = 0;
  while (begin <= name.size()) {
    const std::size_t end = name.find_first_of("/\\", begin);
    const std::string part = name.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    if (part == "..") return "a '..' component";
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return {};
}

bool is_symlink(zip_t* z, zip_uint64_t i) {
  zip_uint8_t opsys = 0;
  zip_uint32_t attributes = 0;
  if (zip_file_get_external_attributes(z, i, 0, &opsys, &attributes) != 0) return false;
  constexpr zip_uint32_t type_mask = 0170000, link_type = 0120000;  // st_mode bits
  return opsys == ZIP_OPSYS_UNIX && ((attributes >> 16) & type_mask) == link_type;
}

// Checks every entry before anything is written.
void CheckEntries(zip_t* z, const std::string& who, const UnpackLimits& limits) {
  const zip_int64_t n = zip_get_num_entries(z, 0);
  if (n < 0 || static_cast<std::uint64_t>(n) > limits.max_entries)
    throw FmuError(who + ": more than " + std::to_string(limits.max_entries) + " entries");
  std::uint64_t total = 0;
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* raw = zip_get_name(z, static_cast<zip_uint64_t>(i), 0);
    const std::string name = raw ? raw : "";
    const std::string why = UnsafeName(name);
    if (!why.empty())
      throw FmuError(who + ": entry '" + name + "' would unpack outside its folder (" + why + ")");
    if (is_symlink(z, static_cast<zip_uint64_t>(i)))
      throw FmuError(who + ": entry '" + name + "' is a symbolic link (refused: it could point outside its folder)");
    zip_stat_t st;
    if (zip_stat_index(z, static_cast<zip_uint64_t>(i), 0, &st) == 0 && (st.valid & ZIP_STAT_SIZE)) {
      total += st.size;
      if (total > limits.max_total_bytes)
        throw FmuError(who + ": unpacks to more than " + std::to_string(limits.max_total_bytes) +
                       " bytes (the limit for an FMU)");
    }
  }
  if (zip_name_locate(z, "modelDescription.xml", 0) < 0)
    throw FmuError(who + ": no modelDescription.xml at the archive's top level");
}

struct FileClose {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
struct ZipFileClose {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};

// Streams one entry to `target`, adding its bytes to `total` and stopping past the limit.
void ExtractEntry(zip_t* z, zip_uint64_t i, const std::string& name, const fs::path& target,
                   const std::string& who, const UnpackLimits& limits, std::uint64_t& total) {
  std::unique_ptr<zip_file_t, ZipFileClose> in(zip_fopen_index(z, i, 0));
  if (!in) throw FmuError(who + ": entry '" + name + "' cannot be read (damaged or encrypted)");
  std::unique_ptr<std::FILE, FileClose> out(std::fopen(target.c_str(), "wb"));
  if (!out) throw FmuError(who + ": cannot write " + target.string() + " in the FMU cache");
  std::vector<char> buf(1 << 16);
  for (;;) {
    const zip_int64_t got = zip_fread(in.get(), buf.data(), buf.size());
    if (got < 0) throw FmuError(who + ": entry '" + name + "' is damaged");
    if (got == 0) break;
    total += static_cast<std::uint64_t>(got);
    if (total > limits.max_total_bytes)
      throw FmuError(who + ": unpacks to more than " + std::to_string(limits.max_total_bytes) +
                     " bytes (the limit for an FMU)");
    if (std::fwrite(buf.data(), 1, static_cast<std::size_t>(got), out.get()) != static_cast<std::size_t>(got))
      throw FmuError(who + ": cannot write " + target.string() + " in the FMU cache (disk full?)");
  }
  if (std::fclose(out.release()) != 0)
    throw FmuError(who + ": cannot write " + target.string() + " in the FMU cache");
}

void ExtractAll(zip_t* z, const fs::path& into, const std::string& who, const UnpackLimits& limits) {
  const zip_int64_t n = zip_get_num_entries(z, 0);
  std::uint64_t total = 0;
  for (zip_int64_t i = 0; i < n; ++i) {
    const std::string name = zip_get_name(z, static_cast<zip_uint64_t>(i), 0);
    const fs::path target = into / name;
    std::error_code ec;
    if (name.back() == '/') {
      fs::create_directories(target, ec);
    } else {
      fs::create_directories(target.parent_path(), ec);
      if (!ec) ExtractEntry(z, static_cast<zip_uint64_t>(i), name, target, who, limits, total);
    }
    if (ec) throw FmuError(who + ": cannot create " + target.parent_path().string() + " in the FMU cache");
  }
}

fs::path MakeTemporaryFolder(const fs::path& root, const std::string& hash, const std::string& who) {
  std::string pattern = (root / (".tmp-" + hash.substr(0, 16) + "-XXXXXX")).string();
  if (!mkdtemp(pattern.data())) throw FmuError(who + ": cannot create a folder in the FMU cache " + root.string());
  return pattern;
}

// The cache key: the archive's SHA-256 (core/digest), a failure as the FMU library's own error.
std::string ContentKey(const fs::path& archive) {
  try {
    return digest::sha256_of_file(archive);
  } catch (const digest::DigestError& e) {
    throw FmuError(e.what());
  }
}

}  // namespace

fs::path DefaultCacheRoot() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "cicada" / "fmu";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "cicada" / "fmu";
  std::error_code ec;
  return fs::temp_directory_path(ec) / ("cicada-fmu-" + std::to_string(getuid()));
}

namespace {

// The entry, unpacked if it is not complete yet (first rename wins), not yet leased.
void EnsureUnpacked(zip_t* z, const fs::path& cache_root, const UnpackedArchive& out, const std::string& who,
                     const UnpackLimits& limits) {
  std::error_code ec;
  if (fs::exists(out.folder / "modelDescription.xml", ec)) return;  // complete: renamed in whole
  fs::create_directories(cache_root, ec);
  if (ec) throw FmuError(who + ": cannot create the FMU cache " + cache_root.string());
  const fs::path tmp = MakeTemporaryFolder(cache_root, out.sha256, who);
  try {
    ExtractAll(z, tmp, who, limits);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  fs::rename(tmp, out.folder, ec);
  if (ec) {  // another process renamed first: use its folder
    fs::remove_all(tmp, ec);
    if (!fs::exists(out.folder / "modelDescription.xml", ec))
      throw FmuError(who + ": cannot move the unpacked FMU into the cache " + out.folder.string());
  }
}

// Once per cache root in a process: what is stale there goes (an FMU in use stays).
void EvictOnce(const fs::path& cache_root) {
  static std::mutex mutex;
  static std::set<fs::path> done;
  std::lock_guard<std::mutex> lock(mutex);
  if (done.insert(cache_root).second) EvictStale(cache_root);
}

}  // namespace

UnpackedArchive UnpackArchive(const fs::path& archive, const fs::path& cache_root,
                               const UnpackLimits& limits) {
  const std::string who = archive.string();
  Zip z = OpenZip(archive, who);
  CheckEntries(z.get(), who, limits);
  UnpackedArchive out{cache_root / ContentKey(archive), "", nullptr};
  out.sha256 = out.folder.filename().string();
  // Another process may evict the entry between its unpacking and our lease: then unpack again.
  // A lease that cannot be taken on an entry that is there (a read-only cache) is done without.
  for (int attempt = 0; attempt < 3 && !out.lease; ++attempt) {
    EnsureUnpacked(z.get(), cache_root, out, who, limits);
    auto lease = std::make_shared<CacheLease>(LeaseEntry(out.folder));
    std::error_code ec;
    if (lease->held() || fs::exists(out.folder / "modelDescription.xml", ec)) out.lease = std::move(lease);
  }
  if (!out.lease) throw FmuError(who + ": the FMU cache entry " + out.folder.string() + " keeps disappearing");
  EvictOnce(cache_root);
  return out;
}

}  // namespace cicada::fmi
