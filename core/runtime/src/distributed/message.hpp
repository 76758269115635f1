// Private: the messages between ranks (distribution.hpp), as flat bytes: a kind, then fixed-width
// numbers and length-prefixed texts. Doubles travel as their bytes, so every value arrives exact.
// Every rank runs the same build, hence the same byte order.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "cicada/runtime/diagnostics.hpp"

namespace cicada::runtime {

enum class MessageKind : char {
  Hello = 'H',    // rank -> 0: host, load error, fingerprints
  Verdict = 'V',  // 0 -> rank: "" = go, else the refusal
  Batch = 'B',    // 0 -> rank: a slice of candidate rows
  Scores = 'S',   // rank -> 0: fitness, status, captures and failure reasons (isolated) of the slice
  Jobs = 'J',     // 0 -> rank: compare (method, run) indices
  Records = 'R',  // rank -> 0: their records (JSON)
  Error = 'E',    // rank -> 0: what failed
  Stop = 'Q',     // 0 -> rank: serve no more
};

class MessageWriter {
 public:
  explicit MessageWriter(MessageKind k) { bytes_.push_back(static_cast<char>(k)); }
  template <class T>
  void Put(T v) {
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void PutDoubles(const double* v, size_t n) {
    Put<uint64_t>(n);
    bytes_.append(reinterpret_cast<const char*>(v), n * sizeof(double));
  }
  void PutText(const std::string& s) {
    Put<uint64_t>(s.size());
    bytes_ += s;
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class MessageReader {
 public:
  // Reads `bytes` in place: they must outlive the reader (a temporary is refused).
  explicit MessageReader(const std::string& bytes) : b_(bytes) {
    if (b_.empty()) throw RunError("distributed run: an empty message arrived");
  }
  explicit MessageReader(std::string&&) = delete;
  MessageKind kind() const { return static_cast<MessageKind>(b_[0]); }
  template <class T>
  T Get() {
    T v;
    std::memcpy(&v, Take(sizeof v), sizeof v);
    return v;
  }
  void GetDoubles(std::vector<double>& out) {
    const uint64_t n = Get<uint64_t>();
    out.resize(n);
    if (n) std::memcpy(out.data(), Take(n * sizeof(double)), n * sizeof(double));
  }
  std::string GetText() {
    const uint64_t n = Get<uint64_t>();
    return std::string(Take(n), n);
  }

 private:
  const char* Take(size_t n) {
    if (pos_ + n > b_.size()) throw RunError("distributed run: a message ended early (ranks of different builds?)");
    const char* p = b_.data() + pos_;
    pos_ += n;
    return p;
  }
  const std::string& b_;
  size_t pos_ = 1;
};

}  // namespace cicada::runtime
