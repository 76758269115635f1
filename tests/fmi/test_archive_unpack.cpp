// Unpacking: the cache, and every archive the importer must refuse before writing anything.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <vector>

#include "cicada/fmi/archive_unpack.hpp"
#include "cicada/fmi/cache_eviction.hpp"
#include "cicada/fmi/fmu_error.hpp"
#include "cicada/digest/sha256.hpp"
#include "fmu_fixtures.hpp"

using namespace fmi_test;

namespace {

const std::string minimal_md =
    "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"{x}\">\n"
    "  <CoSimulation modelIdentifier=\"m\"/>\n  <ModelVariables/>\n</fmiModelDescription>\n";

std::string refusal(const fs::path& archive, const cf::UnpackLimits& limits = {}) {
  try {
    cf::UnpackArchive(archive, scratch() / "refused_cache", limits);
  } catch (const cf::FmuError& e) {
    return e.what();
  }
  return "(accepted)";
}

bool cache_is_empty() {
  const fs::path root = scratch() / "refused_cache";
  return !fs::exists(root) || fs::is_empty(root);
}

}  // namespace

TEST_CASE("sha256 gives the FIPS 180-4 digests") {
  CHECK(cicada::digest::sha256_hex("", 0) == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(cicada::digest::sha256_hex("abc", 3) == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string two_blocks = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  CHECK(cicada::digest::sha256_hex(two_blocks.data(), two_blocks.size()) ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST_CASE("an FMU unpacks into a folder named by its hash, reused by the next open") {
  const fs::path a = make_zip("cache_a.fmu", {{"modelDescription.xml", minimal_md}, {"resources/data.txt", "42"}});
  const fs::path root = scratch() / "cache_reuse";
  const cf::UnpackedArchive first = cf::UnpackArchive(a, root);
  CHECK(first.folder == root / cicada::digest::sha256_of_file(a));
  CHECK(read_text(first.folder / "resources" / "data.txt") == "42");
  // A copy under another name shares the folder; nothing else is left in the cache root.
  const fs::path b = scratch() / "cache_b.fmu";
  fs::copy_file(a, b, fs::copy_options::overwrite_existing);
  fs::remove(first.folder / "resources" / "data.txt");  // proves the second open does not unpack again
  const cf::UnpackedArchive second = cf::UnpackArchive(b, root);
  CHECK(second.folder == first.folder);
  CHECK_FALSE(fs::exists(second.folder / "resources" / "data.txt"));
  CHECK(std::distance(fs::directory_iterator(root), fs::directory_iterator()) == 1);
}

TEST_CASE("a file that is not a zip archive is refused by name") {
  const fs::path p = scratch() / "not_a_zip.fmu";
  std::ofstream(p) << "this is plain text, not an archive\n";
  const std::string e = refusal(p);
  CHECK(e.find("not_a_zip.fmu") != std::string::npos);
  CHECK(e.find("not a zip archive") != std::string::npos);
  CHECK(refusal(scratch() / "absent.fmu").find("absent.fmu: cannot be opened") != std::string::npos);
}

TEST_CASE("an archive without modelDescription.xml is refused by name") {
  const fs::path p = make_zip("no_md.fmu", {{"binaries/linux64/m.so", "x"}, {"sub/modelDescription.xml", minimal_md}});
  const std::string e = refusal(p);
  CHECK(e.find("no_md.fmu") != std::string::npos);
  CHECK(e.find("no modelDescription.xml") != std::string::npos);
  CHECK(cache_is_empty());
}

TEST_CASE("zip-slip entries are refused before anything is written") {
  const Entry md{"modelDescription.xml", minimal_md};
  const std::string dotdot = refusal(make_zip("slip_dotdot.fmu", {md, {"resources/../../evil.txt", "x"}}));
  CHECK(dotdot.find("slip_dotdot.fmu: entry 'resources/../../evil.txt' would unpack outside its folder") != std::string::npos);
  const std::string absolute = refusal(make_zip("slip_absolute.fmu", {md, {"/tmp/evil.txt", "x"}}));
  CHECK(absolute.find("entry '/tmp/evil.txt' would unpack outside its folder (an absolute path)") != std::string::npos);
  const std::string backslash = refusal(make_zip("slip_backslash.fmu", {md, {"resources\\..\\..\\evil.txt", "x"}}));
  CHECK(backslash.find("would unpack outside its folder") != std::string::npos);
  const std::string link = refusal(make_zip("slip_link.fmu", {md, {"resources/link", "/etc/passwd", true}}));
  CHECK(link.find("slip_link.fmu: entry 'resources/link' is a symbolic link") != std::string::npos);
  CHECK(cache_is_empty());
  CHECK_FALSE(fs::exists(scratch() / "evil.txt"));
}

TEST_CASE("an archive that unpacks beyond the size limit is refused with the limit") {
  const std::string zeros(4 << 20, '\0');  // 4 MiB that deflate to a few kB
  const fs::path p = make_zip("huge.fmu", {{"modelDescription.xml", minimal_md}, {"resources/zeros.bin", zeros}});
  cf::UnpackLimits limits;
  limits.max_total_bytes = 1 << 20;
  CHECK(fs::file_size(p) < (1u << 20));
  const std::string e = refusal(p, limits);
  CHECK(e.find("huge.fmu: unpacks to more than 1048576 bytes") != std::string::npos);
  CHECK(cache_is_empty());
  limits.max_entries = 1;
  CHECK(refusal(p, limits).find("more than 1 entries") != std::string::npos);
}

TEST_CASE("processes unpacking the same archive at once all get the complete folder") {
  const fs::path a = make_zip("concurrent.fmu", {{"modelDescription.xml", minimal_md}, {"resources/big.bin", std::string(1 << 20, 'x')}});
  const fs::path root = scratch() / "cache_concurrent";
  std::vector<pid_t> children;
  for (int i = 0; i < 4; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {
      try {
        const cf::UnpackedArchive u = cf::UnpackArchive(a, root);
        _exit(fs::file_size(u.folder / "resources" / "big.bin") == (1u << 20) ? 0 : 1);
      } catch (...) {
        _exit(2);
      }
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = -1;
    waitpid(pid, &status, 0);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
  }
  // One folder, no temporary left behind.
  CHECK(std::distance(fs::directory_iterator(root), fs::directory_iterator()) == 1);
  CHECK(fs::exists(root / cicada::digest::sha256_of_file(a) / "modelDescription.xml"));
}

namespace {

// Rewrites the uncompressed size of every entry in both headers (a lying archive).
void declare_size(const fs::path& archive, std::uint32_t size) {
  std::string bytes = read_text(archive);
  auto patch = [&](const std::string& signature, std::size_t offset) {
    for (std::size_t at = bytes.find(signature); at != std::string::npos; at = bytes.find(signature, at + 4))
      for (int i = 0; i < 4; ++i) bytes[at + offset + i] = static_cast<char>((size >> (8 * i)) & 0xFF);
  };
  patch(std::string("PK\x03\x04", 4), 22);  // local file header
  patch(std::string("PK\x01\x02", 4), 24);  // central directory
  std::ofstream(archive, std::ios::binary) << bytes;
}

}  // namespace

TEST_CASE("an archive that lies about its sizes is still bounded while unpacking, and leaves nothing") {
  const std::string zeros(4 << 20, '\0');
  const fs::path p = make_zip("lying.fmu", {{"resources/zeros.bin", zeros}, {"modelDescription.xml", minimal_md}});
  declare_size(p, 100);
  cf::UnpackLimits limits;
  limits.max_total_bytes = 1 << 20;
  const std::string e = refusal(p, limits);
  CHECK(e.find("lying.fmu: unpacks to more than 1048576 bytes") != std::string::npos);
  CHECK(cache_is_empty());
}

namespace {

void make_old(const fs::path& p, std::chrono::hours age) {
  fs::last_write_time(p, fs::file_time_type::clock::now() - age);
}

bool removed(const std::vector<fs::path>& list, const fs::path& p) {
  return std::find(list.begin(), list.end(), p) != list.end();
}

}  // namespace

TEST_CASE("eviction removes dead extractions and entries unused for 30 days, and nothing else") {
  const fs::path root = scratch() / "evict_policy";
  fs::remove_all(root);
  const fs::path a = make_zip("evict_a.fmu", {{"modelDescription.xml", minimal_md}});
  const fs::path entry = cf::UnpackArchive(a, root).folder;  // the lease ends with the temporary
  fs::create_directories(root / ".tmp-0123456789abcdef-dead01");
  fs::create_directories(root / ".tmp-0123456789abcdef-alive1");
  fs::create_directories(root / "mine");
  std::ofstream(root / "notes.txt") << "a user's file\n";
  make_old(root / ".tmp-0123456789abcdef-dead01", std::chrono::hours(2));
  make_old(root / "mine", std::chrono::hours(24 * 365));
  make_old(root / "notes.txt", std::chrono::hours(24 * 365));
  make_old(entry, std::chrono::hours(24 * 31));

  const std::vector<fs::path> gone = cf::EvictStale(root);
  CHECK(gone.size() == 2);
  CHECK(removed(gone, entry));
  CHECK(removed(gone, root / ".tmp-0123456789abcdef-dead01"));
  CHECK_FALSE(fs::exists(entry));
  CHECK_FALSE(fs::exists(root / ".tmp-0123456789abcdef-dead01"));
  CHECK(fs::exists(root / ".tmp-0123456789abcdef-alive1"));  // an extraction that may be running
  CHECK(fs::exists(root / "mine"));                          // not cicada's: never touched
  CHECK(fs::exists(root / "notes.txt"));
  // Nothing half-removed is left behind (the entry was moved aside, then deleted).
  for (const auto& e : fs::directory_iterator(root)) CHECK(e.path().filename().string().rfind(".evict-", 0) != 0);
}

TEST_CASE("an FMU in use is never evicted, whatever its age; opening one makes it young again") {
  const fs::path root = scratch() / "evict_in_use";
  fs::remove_all(root);
  const fs::path a = make_zip("evict_in_use.fmu", {{"modelDescription.xml", minimal_md}, {"resources/d.txt", "7"}});
  cf::UnpackedArchive open_one = cf::UnpackArchive(a, root);
  REQUIRE(open_one.lease);
  CHECK(open_one.lease->held());
  make_old(open_one.folder, std::chrono::hours(24 * 400));
  CHECK(cf::EvictStale(root).empty());  // held by this process's lease
  CHECK(fs::exists(open_one.folder / "resources" / "d.txt"));

  open_one.lease.reset();  // closed: now it is an old, unused entry
  make_old(open_one.folder, std::chrono::hours(24 * 400));
  CHECK(cf::UnpackArchive(a, root).folder == open_one.folder);  // a use, closed at once: its time is now
  CHECK(cf::EvictStale(root).empty());
  CHECK(fs::exists(open_one.folder / "resources" / "d.txt"));
}

TEST_CASE("an evicted FMU is unpacked again by the next open") {
  const fs::path root = scratch() / "evict_then_open";
  fs::remove_all(root);
  const fs::path a = make_zip("evict_reopen.fmu", {{"modelDescription.xml", minimal_md}, {"resources/d.txt", "9"}});
  const fs::path entry = cf::UnpackArchive(a, root).folder;
  make_old(entry, std::chrono::hours(24 * 31));
  REQUIRE(cf::EvictStale(root).size() == 1);
  const cf::UnpackedArchive again = cf::UnpackArchive(a, root);
  CHECK(again.folder == entry);
  CHECK(read_text(entry / "resources" / "d.txt") == "9");
}
