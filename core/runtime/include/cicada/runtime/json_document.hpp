// A JSON file parsed with the positions of its values, so that errors about the config can say
// "file:line:col". One pass of nlohmann_json's SAX parser builds the value and records where each
// value starts; the same pass refuses what the library would take silently: a key twice in one
// object (the last one would win) and nesting deeper than kMaxDepth.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cicada/runtime/diagnostics.hpp"

namespace cicada::runtime {

using Json = nlohmann::ordered_json;  // keeps the file's key order: graph order is file order

class JsonDocument {
 public:
  // Arrays and objects nest at most this deep (a config needs fewer than ten levels). Deeper
  // input is refused at the bracket that goes too deep.
  static constexpr int kMaxDepth = 256;

  // Throw ConfigError with line and column on a syntax error, a duplicate key (both positions),
  // nesting beyond kMaxDepth, a number beyond a double's range, or an unreadable file.
  static JsonDocument Load(const std::string& path);
  static JsonDocument Parse(const std::string& text, const std::string& name);

  const Json& root() const { return root_; }
  Json& root() { return root_; }
  const std::string& file() const { return file_; }

  // A diagnostic located at the value with this JSON pointer ("/components/pid/params/kp"), or
  // at its nearest located ancestor.
  Diagnostic At(const std::string& pointer, const std::string& message) const;

  // Where a value starts: one node per value of the parsed text, children by key or index.
  struct Position {
    int line = 0, column = 0;          // of the value
    int key_line = 0, key_column = 0;  // of its key, for an object member
    std::map<std::string, size_t> members;
    std::vector<size_t> items;
  };

 private:
  std::string file_;
  Json root_;
  std::vector<Position> positions_;  // [0] is the root's, when the text held a value
};

// "/a/b" + "c" -> "/a/b/c", escaping per RFC 6901.
std::string PointerJoin(const std::string& base, const std::string& token);

// "/a~1b/0" -> {"a/b", "0"}: the unescaped tokens of a JSON pointer (RFC 6901); "" -> {}.
std::vector<std::string> PointerTokens(const std::string& pointer);

}  // namespace cicada::runtime
