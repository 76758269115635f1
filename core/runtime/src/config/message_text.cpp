#include "cicada/runtime/message_text.hpp"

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

// line cut to `limit` bytes (not inside a UTF-8 sequence), with how much was left out.
std::string Cut(const std::string& line, size_t limit = kMessageLimit) {
  if (line.size() <= limit) return line;
  size_t end = limit;
  while (end > 0 && (static_cast<unsigned char>(line[end]) & 0xC0) == 0x80) --end;
  return line.substr(0, end) + " ... [cut: " + std::to_string(line.size() - end) + " more characters]";
}

}  // namespace

std::string PluginMessage(const char* text) {
  if (!text) return "";
  std::string out;
  for (const char* p = text; *p; ++p) {
    if (Control(static_cast<unsigned char>(*p))) Escape(static_cast<unsigned char>(*p), out);
    else out += *p;
  }
  return Cut(out);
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
