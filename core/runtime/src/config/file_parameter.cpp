#include "cicada/runtime/file_parameter.hpp"

#include <algorithm>

#include <boost/filesystem.hpp>


namespace cicada::runtime {

namespace fs = boost::filesystem;

std::string ConfigFolder(const JsonDocument& doc) {
  const fs::path file(doc.file());
  return file.filename().string().find('<') == 0 ? std::string() : file.parent_path().string();
}

std::string ResolvePath(const std::string& value, const std::string& kind, const std::string& folder,
                        const std::string& what, std::string& why) {
  boost::system::error_code ec;
  const fs::path base = folder.empty() ? fs::current_path(ec) : fs::absolute(folder);
  const fs::path p = fs::absolute(fs::path(value), base).lexically_normal();
  const bool there = kind == "folder" ? fs::is_directory(p, ec) : fs::is_regular_file(p, ec);
  if (there) return p.string();
  // There, but the other kind: say which (one message for every reader, test_one_message.cpp).
  if (kind == "folder" ? fs::exists(p, ec) : fs::is_directory(p, ec)) {
    why = what + ": " + p.string() + (kind == "folder" ? ": is a file, not a folder" : ": is a folder, not a file");
    return "";
  }
  const char* from = folder.empty() ? " (relative to the working directory)" : " (relative to the config's folder)";
  why = what + ": no " + (kind == "folder" ? "folder " : "file ") + p.string() +
        (fs::path(value).is_relative() ? from : "");
  return "";
}

void ResolvePathParameters(const JsonDocument& doc, const std::string& ptr, const std::string& who,
                           const Descriptor& d, Json& params, std::vector<Diagnostic>& errors) {
  const std::string folder = ConfigFolder(doc);
  for (const ParamInfo& p : d.parameters) {
    if (p.path.empty() || !params.is_object() || !params.contains(p.name) || !params[p.name].is_string()) continue;
    const std::string value = params[p.name].get<std::string>();
    if (value.empty() || std::find(p.path_words.begin(), p.path_words.end(), value) != p.path_words.end()) continue;
    std::string why;
    const std::string path = ResolvePath(value, p.path, folder, "parameter '" + p.name + "'", why);
    if (path.empty())
      errors.push_back(doc.At(PointerJoin(ptr, p.name), who + why));
    else
      params[p.name] = path;
  }
}

}  // namespace cicada::runtime
