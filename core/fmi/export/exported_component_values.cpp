// fmi2Get* / fmi2Set* of an exported component: inputs and outputs are Real; each parameter has
// the FMI type of its cicada type (real: Real, integer: Integer, boolean: Boolean) and, being
// fixed, is set only before exitInitializationMode.
#include <cmath>

#include "exported_component.hpp"

namespace cicada::fmi_export {

namespace {
std::string FmiType(const std::string& cicada_type) {
  return cicada_type == "integer" ? "Integer" : cicada_type == "boolean" ? "Boolean" : "Real";
}
}  // namespace

fmi2Status ExportedComponent::Get(const fmi2ValueReference vr[], size_t n, double out[], const char* type) {
  if (state_ == State::failed) return Refuse(std::string("fmi2Get") + type + " after an error (reset or free the instance)");
  const unsigned nu = static_cast<unsigned>(manifest_.nu), ny = static_cast<unsigned>(manifest_.ny);
  for (size_t i = 0; i < n; ++i) {
    const unsigned r = vr[i];
    if (r < nu + ny) {
      if (std::string(type) != "Real") return Refuse("value reference " + std::to_string(r) + " is a Real, not a " + type);
      if (r >= nu) {
        const fmi2Status s = RefreshOutputs();
        if (s != fmi2OK && s != fmi2Warning) return s;
      }
      out[i] = r < nu ? u_[r] : y_[r - nu];
      continue;
    }
    const size_t p = r - nu - ny;
    if (p >= values_.size()) return Refuse("no variable has value reference " + std::to_string(r));
    if (FmiType(manifest_.parameters[p].type) != type)
      return Refuse("value reference " + std::to_string(r) + " is the " + FmiType(manifest_.parameters[p].type) + " " +
                    manifest_.parameters[p].name + ", not a " + type);
    out[i] = values_[p];
  }
  return fmi2OK;
}

fmi2Status ExportedComponent::Set(const fmi2ValueReference vr[], size_t n, const double in[], const char* type) {
  if (state_ == State::failed || state_ == State::terminated)
    return Refuse(std::string("fmi2Set") + type + " after an error or terminate");
  const unsigned nu = static_cast<unsigned>(manifest_.nu), ny = static_cast<unsigned>(manifest_.ny);
  for (size_t i = 0; i < n; ++i) {
    const unsigned r = vr[i];
    if (r < nu) {
      if (std::string(type) != "Real") return Refuse("value reference " + std::to_string(r) + " is a Real, not a " + type);
      if (u_[r] != in[i]) y_current_ = false;
      u_[r] = in[i];
      continue;
    }
    if (r < nu + ny) return Refuse("value reference " + std::to_string(r) + " is an output: it cannot be set");
    const size_t p = r - nu - ny;
    if (p >= values_.size()) return Refuse("no variable has value reference " + std::to_string(r));
    const ExportedParameter& par = manifest_.parameters[p];
    if (FmiType(par.type) != type)
      return Refuse("value reference " + std::to_string(r) + " is the " + FmiType(par.type) + " " + par.name + ", not a " + type);
    if (state_ == State::stepping) return Refuse("the parameter " + par.name + " is fixed: set it before fmi2ExitInitializationMode");
    if (!(in[i] >= par.lo && in[i] <= par.hi))
      return Refuse("the parameter " + par.name + " = " + Number(in[i]) + " is outside [" + Number(par.lo) + ", " + Number(par.hi) + "]");
    if (values_[p] != in[i]) DropBlock();  // started in initialisation mode with the old value
    values_[p] = in[i];
  }
  return fmi2OK;
}

}  // namespace cicada::fmi_export
