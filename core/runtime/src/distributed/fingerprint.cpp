// Component fingerprints for the start-up check of a distributed run (distribution.hpp): a rank
// that loaded another build of a plugin would give other numbers, so it is refused up front.
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include <boost/filesystem.hpp>

#include "cicada/runtime/distribution.hpp"

namespace cicada::runtime {

namespace {

// FNV-1a, 64 bits, of a file's bytes ("" when it cannot be read): the plugin folders are a few MB.
std::string FileHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  uint64_t h = 1469598103934665603ull;
  char buf[1 << 16];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
  }
  std::ostringstream s;
  s << std::hex << std::setw(16) << std::setfill('0') << h;
  return s.str();
}

}  // namespace

Json ComponentFingerprints(const PluginRegistry& registry) {
  std::map<std::string, std::string> hashes;  // per library file, hashed once
  Json out = Json::object();
  auto add = [&](const Descriptor& d, const std::string& library) {
    auto it = hashes.find(library);
    if (it == hashes.end()) it = hashes.emplace(library, FileHash(library)).first;
    out[d.name] = {{"kind", d.kind}, {"version", d.version},
                   {"library", boost::filesystem::path(library).filename().string()}, {"hash", it->second}};
  };
  for (const BlockFactory& b : registry.blocks()) add(b.descriptor, b.library);
  for (const OptimizerFactory& o : registry.optimizers()) add(o.descriptor, o.library);
  return out;
}

}  // namespace cicada::runtime
