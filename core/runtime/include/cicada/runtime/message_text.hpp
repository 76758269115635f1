// Text that came from elsewhere (a plugin's last_error, a file's content) made fit for a terminal
// and a log: control bytes escaped (\x1b cannot recolour or clear the user's terminal, \r cannot
// overwrite the line before), and each message cut to kMessageLimit characters, marked as cut,
// so a plugin that returns a megabyte does not bury the one line that matters.
#pragma once

#include <cstddef>
#include <string>

namespace cicada::runtime {

constexpr size_t kMessageLimit = 2000;

// A plugin's message as one line: every control byte escaped (newline included, as \n), then cut.
std::string PluginMessage(const char* text);
// A message about to be printed: control bytes but newline and tab escaped, each line cut at
// twice kMessageLimit (room for the location and prefix around a cut plugin message).
std::string TerminalText(const std::string& text);

}  // namespace cicada::runtime
