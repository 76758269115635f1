#include "config/config_access.hpp"

#include "cicada/runtime/whole_number.hpp"

namespace cicada::runtime {

std::string KeyName(const std::string& pointer) {
  std::string name;
  for (const std::string& raw : PointerTokens(pointer)) {
    const bool index = !raw.empty() && raw.find_first_not_of("0123456789") == std::string::npos;
    name += index ? "[" + raw + "]" : (name.empty() ? "" : ".") + raw;
  }
  return name.empty() ? "the config" : name;
}

std::string Quoted(const Json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  std::string s = v.dump(-1, ' ', false, Json::error_handler_t::replace);
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

const Json* ConfigAccess::Find(const Json& obj, const std::string& key) {
  if (!obj.is_object()) return nullptr;
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

void ConfigAccess::Wrong(const std::string& ptr, const std::string& what, const Json& got) {
  Error(ptr, KeyName(ptr) + " must be " + what + ", got " + Quoted(got));
}

std::string ConfigAccess::String(const std::string& ptr, const Json& obj, const std::string& key,
                                 const std::string& def) {
  const Json* v = Find(obj, key);
  if (!v) return def;
  if (!v->is_string()) {
    Wrong(PointerJoin(ptr, key), "a string", *v);
    return def;
  }
  return v->get<std::string>();
}

double ConfigAccess::Number(const std::string& ptr, const Json& obj, const std::string& key, double def) {
  const Json* v = Find(obj, key);
  if (!v) return def;
  if (!v->is_number()) {
    Wrong(PointerJoin(ptr, key), "a number", *v);
    return def;
  }
  return v->get<double>();
}

int64_t ConfigAccess::Whole(const std::string& ptr, const Json& obj, const std::string& key, int64_t lo, int64_t hi,
                           int64_t def, const std::string& meaning) {
  const Json* v = Find(obj, key);
  if (!v) return def;
  const WholeNumber w = ReadWhole(*v, lo, hi);
  if (w.verdict == WholeNumber::Verdict::kWhole) return w.value;
  const std::string at = PointerJoin(ptr, key);
  Error(at, WholeNumberMessage(w, KeyName(at), std::to_string(lo), std::to_string(hi), meaning, Quoted(*v)));
  return def;
}

uint64_t ConfigAccess::UnsignedWhole(const std::string& ptr, const Json& obj, const std::string& key, uint64_t def) {
  const Json* v = Find(obj, key);
  if (!v) return def;
  const WholeNumber w = ReadUnsignedWhole(*v);
  if (w.verdict == WholeNumber::Verdict::kWhole) return w.unsigned_value;
  const std::string at = PointerJoin(ptr, key);
  Error(at, WholeNumberMessage(w, KeyName(at), "0", std::to_string(UINT64_MAX), "", Quoted(*v)));
  return def;
}

bool ConfigAccess::Boolean(const std::string& ptr, const Json& obj, const std::string& key, bool def) {
  const Json* v = Find(obj, key);
  if (!v) return def;
  if (!v->is_boolean()) {
    Wrong(PointerJoin(ptr, key), "true or false", *v);
    return def;
  }
  return v->get<bool>();
}

const Json& ConfigAccess::Object(const std::string& ptr, const Json& obj, const std::string& key) {
  static const Json empty = Json::object();
  const Json* v = Find(obj, key);
  if (!v) return empty;
  if (!v->is_object()) {
    Wrong(PointerJoin(ptr, key), "an object", *v);
    return empty;
  }
  return *v;
}

const Json& ConfigAccess::Array(const std::string& ptr, const Json& obj, const std::string& key) {
  static const Json empty = Json::array();
  const Json* v = Find(obj, key);
  if (!v) return empty;
  if (!v->is_array()) {
    Wrong(PointerJoin(ptr, key), "an array", *v);
    return empty;
  }
  return *v;
}

}  // namespace cicada::runtime
