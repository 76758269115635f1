#include "cicada/runtime/whole_number.hpp"

#include <cmath>

namespace cicada::runtime {

namespace {

// A JSON number as a whole value: integers as parsed, floats when they have no fraction.
// Values past int64/uint64 are parsed as floats by nlohmann, so they arrive here as doubles.
struct Exact {
  bool whole = false;
  bool negative = false;
  long double magnitude = 0;  // |value| (exact for every integer and every double)
  uint64_t bits = 0;          // |value| when it fits uint64
  bool fits = false;
};

Exact Classify(const nlohmann::ordered_json& v) {
  Exact e;
  if (v.is_number_unsigned()) {
    e.whole = e.fits = true, e.bits = v.get<uint64_t>(), e.magnitude = static_cast<long double>(e.bits);
  } else if (v.is_number_integer()) {
    const int64_t i = v.get<int64_t>();
    e.whole = e.fits = true, e.negative = i < 0;
    e.bits = e.negative ? 0 - static_cast<uint64_t>(i) : static_cast<uint64_t>(i);
    e.magnitude = static_cast<long double>(e.bits);
  } else if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d) || std::floor(d) != d) return e;
    e.whole = true, e.negative = d < 0, e.magnitude = std::fabs(static_cast<long double>(d));
    e.fits = e.magnitude < 18446744073709551616.0L;
    if (e.fits) e.bits = static_cast<uint64_t>(e.magnitude);
  }
  return e;
}

}  // namespace

WholeNumber ReadWhole(const nlohmann::ordered_json& v, int64_t lo, int64_t hi) {
  WholeNumber w;
  const Exact e = Classify(v);
  if (!e.whole) return w;
  w.verdict = WholeNumber::Verdict::kOutOfRange;
  if (!e.fits) return w;
  if (e.negative) {
    const uint64_t min_bits = lo < 0 ? 0 - static_cast<uint64_t>(lo) : 0;
    if (lo >= 0 || e.bits > min_bits) return w;
    w.value = static_cast<int64_t>(0 - e.bits);
  } else {
    if (hi < 0 || e.bits > static_cast<uint64_t>(hi)) return w;
    w.value = static_cast<int64_t>(e.bits);
  }
  if (w.value < lo || w.value > hi) return w;
  w.verdict = WholeNumber::Verdict::kWhole;
  return w;
}

WholeNumber ReadUnsignedWhole(const nlohmann::ordered_json& v) {
  WholeNumber w;
  const Exact e = Classify(v);
  if (!e.whole) return w;
  w.verdict = WholeNumber::Verdict::kOutOfRange;
  if (!e.fits || (e.negative && e.bits != 0)) return w;
  w.verdict = WholeNumber::Verdict::kWhole;
  w.unsigned_value = e.bits;
  return w;
}

static nlohmann::ordered_json ParsedNumber(const std::string& text) {
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text, nullptr, false);
  return j.is_number() ? j : nlohmann::ordered_json();
}

WholeNumber ReadWholeText(const std::string& text, int64_t lo, int64_t hi) { return ReadWhole(ParsedNumber(text), lo, hi); }

WholeNumber ReadUnsignedWholeText(const std::string& text) { return ReadUnsignedWhole(ParsedNumber(text)); }

std::string WholeNumberMessage(const WholeNumber& w, const std::string& name, const std::string& lo,
                               const std::string& hi, const std::string& meaning, const std::string& got) {
  if (w.verdict == WholeNumber::Verdict::kOutOfRange)
    return name + " = " + got + " is out of range: it must be from " + lo + " to " + hi + meaning;
  return name + " must be a whole number from " + lo + " to " + hi + meaning + ", got " + got;
}

}  // namespace cicada::runtime
