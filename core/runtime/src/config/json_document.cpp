#include "cicada/runtime/json_document.hpp"
#include "cicada/numerics/io/input_path.hpp"

#include <deque>
#include <fstream>
#include <sstream>
#include <string_view>
#include <type_traits>

namespace cicada::runtime {

std::string PointerJoin(const std::string& base, const std::string& token) {
  std::string t;
  for (char c : token) {
    if (c == '~') t += "~0";
    else if (c == '/') t += "~1";
    else t += c;
  }
  return base + "/" + t;
}

namespace {

using Position = JsonDocument::Position;

// The value's key order lives in a vector; appending a key known to be new skips its linear search.
static_assert(std::is_base_of_v<std::vector<std::pair<const std::string, Json>>, Json::object_t>,
              "ordered_json's object is expected to be a vector of pairs");

// A SAX handler for nlohmann's parser (iterative: no recursion, whatever the depth): builds the
// value, and follows the text with its own cursor to the start of each token the parser reports,
// so each value gets its line and column in one linear pass. Between two reported tokens the text
// holds only whitespace, ',' and ':'.
class Reader {
 public:
  Reader(const std::string& text, const std::string& name) : s_(text), name_(name) {
    if (s_.compare(0, 3, "\xEF\xBB\xBF") == 0) i_ = 3;  // a UTF-8 byte order mark, skipped by the parser too
  }

  bool null() { return Scalar(nullptr, Literal()); }
  bool boolean(bool v) { return Scalar(v, Literal()); }
  bool number_integer(Json::number_integer_t v) { return Scalar(v, Literal()); }
  bool number_unsigned(Json::number_unsigned_t v) { return Scalar(v, Literal()); }
  bool number_float(Json::number_float_t v, const Json::string_t&) { return Scalar(v, Literal()); }
  bool string(Json::string_t& v) { return Scalar(std::move(v), String()); }
  bool binary(Json::binary_t&) { return false; }  // text has none
  bool start_object(std::size_t) { return Open(Json::object(), true); }
  bool start_array(std::size_t) { return Open(Json::array(), false); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }
  bool key(Json::string_t& k) {
    const Place p = String();
    key_ = std::move(k);
    key_at_ = p;
    return true;
  }
  bool parse_error(std::size_t byte, const std::string& token, const nlohmann::detail::exception& ex) {
    if (ex.id == 406) {  // out_of_range: a number beyond a double
      const Place p = Next();
      Fail(p, "number " + token + " is out of range (beyond a double's +-1.8e308)");
      return false;
    }
    int line = 1, col = 1;
    // nlohmann reports the byte just past the offending token; point inside it.
    for (size_t i = 0; i + 1 < byte && i < s_.size(); ++i) {
      if (s_[i] == '\n') ++line, col = 1;
      else ++col;
    }
    std::string what = ex.what();
    auto pos = what.find("syntax error");
    errors_.push_back(Diagnostic{name_, line, col,
                                 "malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos))});
    return false;
  }

  Json root;
  std::vector<Position> positions;
  std::vector<Diagnostic> errors_;

 private:
  struct Place {
    int line = 0, col = 0;
  };
  struct Frame {
    Json* value;
    size_t node;
    bool object;
    std::string token;  // its key or index in its parent, for messages
  };

  void Step() {
    if (s_[i_] == '\n') ++line_, col_ = 1;
    else ++col_;
    ++i_;
  }
  // To the start of the next token.
  Place Next() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r' ||
                              s_[i_] == ',' || s_[i_] == ':'))
      Step();
    return {line_, col_};
  }
  Place String() {  // a string the parser accepted: from its opening quote past its closing one
    const Place p = Next();
    Step();
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') Step();
      Step();
    }
    if (i_ < s_.size()) Step();
    return p;
  }
  Place Literal() {  // a number, true, false or null
    const Place p = Next();
    while (i_ < s_.size() && std::string_view(" \t\r\n,:]}[{\"").find(s_[i_]) == std::string_view::npos) Step();
    return p;
  }
  Place Bracket() {
    const Place p = Next();
    if (i_ < s_.size()) Step();
    return p;
  }

  void Fail(const Place& p, const std::string& message) { errors_.push_back(Diagnostic{name_, p.line, p.col, message}); }

  // The open object or array: "components.pid", "task.methods[0]"; "" for the root.
  std::string PathOf() const {
    std::string path;
    for (size_t k = 1; k < stack_.size(); ++k) {
      if (!stack_[k - 1].object) path += "[" + stack_[k].token + "]";
      else path += (path.empty() ? "" : ".") + stack_[k].token;
    }
    return path;
  }

  // Puts a value in its place; returns it, or null after a duplicate key.
  Json* Insert(Json v, const Place& p) {
    const size_t node = positions.size();
    Position at;
    at.line = p.line;
    at.column = p.col;
    positions.push_back(std::move(at));
    if (stack_.empty()) {
      root = std::move(v);
      return &root;
    }
    Frame& f = stack_.back();
    if (!f.object) {
      positions[f.node].items.push_back(node);
      f.value->push_back(std::move(v));
      return &f.value->back();
    }
    positions[node].key_line = key_at_.line, positions[node].key_column = key_at_.col;
    auto [it, fresh] = positions[f.node].members.emplace(key_, node);
    if (!fresh) {
      const Position& first = positions[it->second];
      const std::string in = PathOf();
      Fail(key_at_, "duplicate key '" + key_ + "'" + (in.empty() ? "" : " in " + in) + " (first at " + name_ + ":" +
                        std::to_string(first.key_line) + ":" + std::to_string(first.key_column) +
                        "): a key may appear once in an object");
      return nullptr;
    }
    auto& members = static_cast<std::vector<std::pair<const std::string, Json>>&>(f.value->get_ref<Json::object_t&>());
    members.emplace_back(key_, std::move(v));
    return &members.back().second;
  }

  template <typename V>
  bool Scalar(V&& v, const Place& p) {
    Insert(Json(std::forward<V>(v)), p);
    return true;
  }

  bool Open(Json v, bool object) {
    const Place p = Bracket();
    if (stack_.size() >= static_cast<size_t>(JsonDocument::kMaxDepth)) {
      Fail(p, "arrays and objects nest deeper than " + std::to_string(JsonDocument::kMaxDepth) + " levels here");
      return false;
    }
    std::string token = stack_.empty() ? std::string()
                        : stack_.back().object ? key_
                                               : std::to_string(positions[stack_.back().node].items.size());
    const size_t node = positions.size();
    Json* at = Insert(std::move(v), p);
    if (!at) at = &scratch_.emplace_back(object ? Json::object() : Json::array());  // after a duplicate: parse on
    stack_.push_back(Frame{at, node, object, std::move(token)});
    return true;
  }

  bool Close() {
    Bracket();
    stack_.pop_back();
    return true;
  }

  const std::string& s_;
  const std::string& name_;
  size_t i_ = 0;
  int line_ = 1, col_ = 1;
  std::vector<Frame> stack_;
  std::string key_;
  Place key_at_;
  std::deque<Json> scratch_;  // containers under a duplicate key: filled, never kept
};

}  // namespace

JsonDocument JsonDocument::Parse(const std::string& text, const std::string& name) {
  Reader r(text, name);
  const bool ok = Json::sax_parse(text, &r);
  if (!r.errors_.empty()) throw ConfigError(r.errors_);
  if (!ok) throw ConfigError({Diagnostic{name, 0, 0, "malformed JSON"}});
  JsonDocument d;
  d.file_ = name;
  d.root_ = std::move(r.root);
  d.positions_ = std::move(r.positions);
  return d;
}

JsonDocument JsonDocument::Load(const std::string& path) {
  const std::string why = numerics::UnreadableReason(path);
  if (!why.empty()) throw ConfigError({Diagnostic{path, 0, 0, why}});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError({Diagnostic{path, 0, 0, "cannot read the file"}});
  std::ostringstream ss;
  ss << in.rdbuf();
  return Parse(ss.str(), path);
}

std::vector<std::string> PointerTokens(const std::string& pointer) {
  std::vector<std::string> tokens;
  size_t start = pointer.empty() ? std::string::npos : 1;
  while (start != std::string::npos && start <= pointer.size()) {
    const size_t slash = pointer.find('/', start);
    const std::string token = pointer.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    std::string raw;
    for (size_t i = 0; i < token.size(); ++i) {
      if (token[i] == '~' && i + 1 < token.size()) raw += token[++i] == '1' ? '/' : '~';
      else raw += token[i];
    }
    tokens.push_back(std::move(raw));
    start = slash == std::string::npos ? std::string::npos : slash + 1;
  }
  return tokens;
}

Diagnostic JsonDocument::At(const std::string& pointer, const std::string& message) const {
  if (positions_.empty()) return Diagnostic{file_, 0, 0, message};
  // Down the tree token by token, as far as the text had values.
  size_t node = 0;
  for (const std::string& raw : PointerTokens(pointer)) {
    const Position& p = positions_[node];
    if (auto it = p.members.find(raw); it != p.members.end()) {
      node = it->second;
    } else if (!raw.empty() && raw.find_first_not_of("0123456789") == std::string::npos && raw.size() < 10 &&
               std::stoul(raw) < p.items.size()) {
      node = p.items[std::stoul(raw)];
    } else {
      break;
    }
  }
  return Diagnostic{file_, positions_[node].line, positions_[node].column, message};
}

}  // namespace cicada::runtime
