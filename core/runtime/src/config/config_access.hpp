// Private: typed reads of config values. A value of the wrong type becomes a diagnostic at its line
// that names its key ("task.seed must be a whole number >= 0, got \"x\""), never a library
// exception; the caller gets the default, so that one pass reports every problem.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cicada/runtime/json_document.hpp"

namespace cicada::runtime {

// "/task/methods/0/name" -> "task.methods[0].name", as messages name a key.
std::string KeyName(const std::string& pointer);
// A value as a message quotes it: short values as written, arrays and objects by their kind.
std::string Quoted(const Json& v);

class ConfigAccess {
 public:
  ConfigAccess(const JsonDocument& doc, std::vector<Diagnostic>& errors) : doc_(doc), errors_(errors) {}

  // obj[key], or null when obj is not an object or has no such key.
  static const Json* Find(const Json& obj, const std::string& key);

  // obj[key] at ptr/key, checked; absent: def. Wrong type: an error, and def.
  std::string String(const std::string& ptr, const Json& obj, const std::string& key, const std::string& def);
  double Number(const std::string& ptr, const Json& obj, const std::string& key, double def);
  // A whole number in [lo, hi] (2, 2.0 and 2e0 alike; whole_number.hpp). A fraction or another type
  // is "must be a whole number from lo to hi<meaning>", a whole number outside is "out of range".
  int64_t Whole(const std::string& ptr, const Json& obj, const std::string& key, int64_t lo, int64_t hi, int64_t def,
                const std::string& meaning = "");
  // A whole number in [0, 2^64 - 1] (seeds), read as Whole.
  uint64_t UnsignedWhole(const std::string& ptr, const Json& obj, const std::string& key, uint64_t def);
  bool Boolean(const std::string& ptr, const Json& obj, const std::string& key, bool def);
  // The object or array obj[key]; absent or of the wrong type (an error): an empty one.
  const Json& Object(const std::string& ptr, const Json& obj, const std::string& key);
  const Json& Array(const std::string& ptr, const Json& obj, const std::string& key);

  // "<key> must be <what>, got <value>", located at ptr.
  void Wrong(const std::string& ptr, const std::string& what, const Json& got);
  void Error(const std::string& ptr, const std::string& message) { errors_.push_back(doc_.At(ptr, message)); }

 private:
  const JsonDocument& doc_;
  std::vector<Diagnostic>& errors_;
};

}  // namespace cicada::runtime
