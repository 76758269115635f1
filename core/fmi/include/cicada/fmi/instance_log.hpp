#pragma once
// The messages one FMU instance sent to its logger callback, kept (the last few) so that an error
// can quote the FMU's own words.
#include <cstddef>
#include <deque>
#include <string>

namespace cicada::fmi {

class InstanceLog {
 public:
  static constexpr std::size_t kept = 16;
  // status: the FMI status number (0 OK .. 4 Fatal) the FMU logged with.
  void Add(int status, const char* category, const char* message);
  // Messages logged since the last mark(), joined by "; " (empty if none).
  std::string SinceMark() const;
  void Mark() { first_since_mark_ = total_; }
  const std::deque<std::string>& messages() const { return messages_; }

 private:
  std::deque<std::string> messages_;
  std::size_t total_ = 0, first_since_mark_ = 0;
};

}  // namespace cicada::fmi
