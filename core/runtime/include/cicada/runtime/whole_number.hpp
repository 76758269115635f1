// Whole numbers read one way everywhere: config keys, integer plugin parameters, --seed and
// --threads, and the Python module's arguments. 2, 2.0 and 2e0 are the same number (JSON does not
// tell them apart in meaning, and --set writes whatever the user typed); 2.5 is not whole; a whole
// number outside the key's range is "out of range", never "not whole" (docs/experiments.md,
// "Numbers").
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace cicada::runtime {

struct WholeNumber {
  enum class Verdict { kWhole, kNotWhole, kOutOfRange };
  Verdict verdict = Verdict::kNotWhole;
  int64_t value = 0;      // when kWhole (signed ranges)
  uint64_t unsigned_value = 0;  // when kWhole (ReadUnsignedWhole)
};

// v as a whole number in [lo, hi]. Not a number, NaN or a fraction: kNotWhole.
WholeNumber ReadWhole(const nlohmann::ordered_json& v, int64_t lo, int64_t hi);
// v as a whole number in [0, 2^64 - 1] (seeds).
WholeNumber ReadUnsignedWhole(const nlohmann::ordered_json& v);
// Text (a command-line value) read as JSON, then as above; text that is not a JSON number: kNotWhole.
WholeNumber ReadWholeText(const std::string& text, int64_t lo, int64_t hi);
WholeNumber ReadUnsignedWholeText(const std::string& text);

// "<name> must be a whole number from <lo> to <hi><meaning>, got <got>" or
// "<name> = <got> is out of range: <lo> to <hi><meaning>", as the verdict says.
std::string WholeNumberMessage(const WholeNumber& w, const std::string& name, const std::string& lo,
                               const std::string& hi, const std::string& meaning, const std::string& got);

}  // namespace cicada::runtime
