// libFuzzer harness for the config reader: any text either parses into a JsonDocument whose
// every value can be located (as error reports do), or is refused with a ConfigError. Any other
// exception, a crash or undefined behaviour is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "cicada/runtime/json_document.hpp"

using cicada::runtime::Json;
using cicada::runtime::JsonDocument;

namespace {

// Every value's diagnostic, with an explicit stack: the harness must not itself recurse on depth.
void LocateAll(const JsonDocument& doc) {
  std::vector<std::pair<const Json*, std::string>> todo{{&doc.root(), ""}};
  while (!todo.empty()) {
    auto [value, pointer] = std::move(todo.back());
    todo.pop_back();
    (void)doc.At(pointer, "located");
    if (value->is_object()) {
      for (auto it = value->begin(); it != value->end(); ++it)
        todo.emplace_back(&it.value(), cicada::runtime::PointerJoin(pointer, it.key()));
    } else if (value->is_array()) {
      for (size_t i = 0; i < value->size(); ++i)
        todo.emplace_back(&(*value)[i], cicada::runtime::PointerJoin(pointer, std::to_string(i)));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    LocateAll(JsonDocument::Parse(text, "fuzz.json"));
  } catch (const cicada::runtime::ConfigError&) {
    // a refusal, with its position: the expected outcome for bad text
  }
  return 0;
}
