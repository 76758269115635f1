// Writing a file whole, and saying why it failed in plain words (docs/experiments.md,
// "Results"): a full disk names itself and the path, not a stream's "cannot write".
#pragma once

#include <string>

namespace cicada::runtime {

// Writes content to a new file at path (created or truncated); throws RunError naming path and
// the reason; a partly written file is removed.
void WriteNewFile(const std::string& path, const std::string& content);

// The reason of a failed file operation in plain words, with the errno name:
// "the disk is full (ENOSPC)"; other errors as the system says them, with their number.
std::string FileErrorText(int errnum);

}  // namespace cicada::runtime
