#include "cicada/fmi/instance_log.hpp"

namespace cicada::fmi {

void InstanceLog::Add(int status, const char* category, const char* message) {
  static const char* names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
  std::string line = status >= 0 && status <= 5 ? names[status] : "?";
  if (category && *category) line += std::string(" [") + category + "]";
  line += std::string(": ") + (message ? message : "");
  messages_.push_back(std::move(line));
  if (messages_.size() > kept) messages_.pop_front();
  ++total_;
}

std::string InstanceLog::SinceMark() const {
  const std::size_t fresh = total_ - first_since_mark_;
  const std::size_t n = fresh < messages_.size() ? fresh : messages_.size();
  std::string out;
  for (std::size_t i = messages_.size() - n; i < messages_.size(); ++i)
    out += (out.empty() ? "" : "; ") + messages_[i];
  return out;
}

}  // namespace cicada::fmi
