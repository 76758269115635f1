#include "cicada/numerics/io/state_io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace cicada::numerics {

void StateWriter::Tag(const std::string& tag) { os_ << tag << '\n'; }

void StateWriter::Put(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", x);
  os_ << b << ' ';
}

void StateWriter::Put(int64_t x) { os_ << x << ' '; }

void StateWriter::Put(uint64_t x) { os_ << x << ' '; }

void StateWriter::Put(const std::mt19937_64& rng) { os_ << rng << '\n'; }  // the standard's text form

void StateWriter::Put(const std::vector<bool>& v) {
  Put(static_cast<int64_t>(v.size()));
  for (bool e : v) Put(e);
}

void StateReader::Mismatch(const std::string& what) {
  throw std::invalid_argument("state: " + what + " does not match this run (another problem, "
                              "parameters or version?)");
}

std::string StateReader::Token() {
  std::string t;
  if (!(is_ >> t)) throw std::invalid_argument("state: truncated");
  return t;
}

void StateReader::Tag(const std::string& tag) {
  // A tag may hold spaces ("pso 1"): compare word by word.
  size_t at = 0;
  while (at < tag.size()) {
    size_t end = tag.find(' ', at);
    if (end == std::string::npos) end = tag.size();
    if (Token() != tag.substr(at, end - at)) Mismatch("the section '" + tag + "'");
    at = end + 1;
  }
}

void StateReader::Get(double& x) {
  const std::string t = Token();
  char* end = nullptr;
  errno = 0;
  x = std::strtod(t.c_str(), &end);
  if (*end != '\0' || errno == EINVAL) throw std::invalid_argument("state: '" + t + "' is not a number");
}

void StateReader::Get(int64_t& x) {
  const std::string t = Token();
  char* end = nullptr;
  errno = 0;
  x = std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || *end != '\0' || errno == ERANGE)
    throw std::invalid_argument("state: '" + t + "' is not a whole number");
}

void StateReader::Get(int& x) {
  int64_t v = 0;
  Get(v);
  x = static_cast<int>(v);
  if (x != v) throw std::invalid_argument("state: a count is out of range");
}

void StateReader::Get(uint64_t& x) {
  const std::string t = Token();
  char* end = nullptr;
  errno = 0;
  x = std::strtoull(t.c_str(), &end, 10);
  if (t.empty() || t[0] == '-' || *end != '\0' || errno == ERANGE)
    throw std::invalid_argument("state: '" + t + "' is not a whole number");
}

void StateReader::Get(bool& x) {
  int64_t v = 0;
  Get(v);
  if (v != 0 && v != 1) throw std::invalid_argument("state: a flag is not 0 or 1");
  x = v == 1;
}

void StateReader::Get(std::mt19937_64& rng) {
  if (!(is_ >> rng)) throw std::invalid_argument("state: a random generator's state is malformed");
}

void StateReader::Get(std::vector<bool>& v) {
  v.assign(static_cast<size_t>(Count()), false);
  for (size_t i = 0; i < v.size(); ++i) {
    bool b = false;
    Get(b);
    v[i] = b;
  }
}

int64_t StateReader::Count() {
  int64_t n = 0;
  Get(n);
  if (n < 0 || n > (int64_t{1} << 40)) throw std::invalid_argument("state: a size is out of range");
  return n;
}

}  // namespace cicada::numerics
