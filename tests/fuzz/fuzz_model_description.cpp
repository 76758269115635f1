// libFuzzer harness for the FMU model-description reader (modelDescription.xml of FMI 2.0 and
// 3.0, the one file of an FMU that cicada parses itself). Any text is either a description whose
// every variable can be looked up and read, or an FmuError naming the file (and line:col for
// malformed XML); anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cicada/fmi/fmu_error.hpp"
#include "cicada/fmi/model_description.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view xml(reinterpret_cast<const char*>(data), size);
  try {
    const cicada::fmi::ModelDescription md = cicada::fmi::ParseModelDescription(xml, "fuzz.fmu");
    for (const cicada::fmi::Variable& v : md.variables) {
      if (md.Find(v.name) == nullptr) __builtin_trap();  // every parsed variable is found by name
      (void)cicada::fmi::NumericStart(v);
      (void)cicada::fmi::TypeName(v.type);
      (void)cicada::fmi::CausalityName(v.causality);
    }
    for (const cicada::fmi::OutputStructure& o : md.outputs) {
      if (o.variable >= md.variables.size()) __builtin_trap();  // indices are checked by the reader
      if (o.dependencies)
        for (std::size_t d : *o.dependencies)
          if (d >= md.variables.size()) __builtin_trap();
    }
  } catch (const cicada::fmi::FmuError&) {
    // a refusal naming the file
  }
  return 0;
}
