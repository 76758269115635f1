#include "cicada/runtime/message_text.hpp"

#include <algorithm>
#include <cstdio>

namespace cicada::runtime {

namespace {

void Escape(unsigned char c, std::string& out) {
  if (c == '\n') out += "\\n";
  else if (c == '\r') out += "\\r";
  else if (c == '\t') out += "\\t";
  else {
    char hex[8];
    std::snprintf(hex, sizeof hex, "\\x%02x", c);
    out += hex;
  }
}

// A printed line holds a location and a prefix besides a (cut) plugin message.
constexpr size_t kPrintedLineLimit = 2 * kMessageLimit;

bool Control(unsigned char c) { return c < 0x20 || c == 0x7f; }

// line cut to `limit` bytes (not inside a UTF-8 sequence), with how much was left out: of line,
// and `beyond` characters that followed it and were never copied.
std::string Cut(const std::string& line, size_t limit = kMessageLimit, size_t beyond = 0) {
  if (line.size() <= limit && beyond == 0) return line;
  size_t end = std::min(limit, line.size());
  while (end > 0 && end < line.size() && (static_cast<unsigned char>(line[end]) & 0xC0) == 0x80) --end;
  return line.substr(0, end) + " ... [cut: " + std::to_string(line.size() - end + beyond) + " more characters]";
}

}  // namespace

std::string PluginMessage(const char* text) {
  if (!text) return "";
  // Escaped only as far as the cut (plus one UTF-8 sequence), the rest merely counted: a message
  // of megabytes costs one pass over it and kMessageLimit bytes, not a copy of its size.
  std::string out;
  size_t beyond = 0;  // escaped characters past what out holds
  const char* p = text;
  for (; *p && out.size() <= kMessageLimit + 4; ++p) {
    if (Control(static_cast<unsigned char>(*p))) Escape(static_cast<unsigned char>(*p), out);
    else out += *p;
  }
  for (; *p; ++p) {
    const unsigned char c = static_cast<unsigned char>(*p);
    beyond += !Control(c) ? 1 : (c == '\n' || c == '\r' || c == '\t') ? 2 : 4;
  }
  return Cut(out, kMessageLimit, beyond);
}

std::string TerminalText(const std::string& text) {
  std::string out, line;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      out += Cut(line, kPrintedLineLimit) + "\n";
      line.clear();
    } else if (Control(c) && c != '\t') {
      Escape(c, line);
    } else {
      line += ch;
    }
  }
  return out + Cut(line, kPrintedLineLimit);
}

}  // namespace cicada::runtime
