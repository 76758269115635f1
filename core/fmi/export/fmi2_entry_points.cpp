// The FMI 2.0 functions a co-simulation FMU exports (the standard's sections 2.1 and 4.2), over
// ExportedComponent. Optional capabilities the modelDescription does not claim (FMU state,
// directional derivatives, input derivatives, asynchronous steps, strings) return fmi2Error with
// a log message naming the function.
#include <vector>

#include "exported_component.hpp"

using cicada::fmi_export::ExportedComponent;

#define CICADA_FMI2_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

ExportedComponent* Of(fmi2Component c) { return static_cast<ExportedComponent*>(c); }

fmi2Status Unsupported(fmi2Component c, const char* function) {
  if (!c) return fmi2Error;
  return Of(c)->Refuse(std::string(function) + " is not supported by a cicada-exported FMU");
}

// Integer and Boolean values through the component's double-valued access.
template <typename T>
fmi2Status GetAs(fmi2Component c, const fmi2ValueReference vr[], size_t n, T value[], const char* type) {
  if (!c) return fmi2Error;
  std::vector<double> v(n);
  const fmi2Status s = Of(c)->Get(vr, n, v.data(), type);
  if (s == fmi2OK || s == fmi2Warning)
    for (size_t i = 0; i < n; ++i) value[i] = static_cast<T>(v[i]);
  return s;
}

template <typename T>
fmi2Status SetAs(fmi2Component c, const fmi2ValueReference vr[], size_t n, const T value[], const char* type) {
  if (!c) return fmi2Error;
  std::vector<double> v(value, value + n);
  return Of(c)->Set(vr, n, v.data(), type);
}

}  // namespace

CICADA_FMI2_EXPORT const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
CICADA_FMI2_EXPORT const char* fmi2GetVersion(void) { return fmi2Version; }

CICADA_FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t, const fmi2String[]) {
  if (!c) return fmi2Error;
  Of(c)->SetLogging(on != fmi2False);
  return fmi2OK;
}

CICADA_FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                                 const fmi2CallbackFunctions* callbacks, fmi2Boolean, fmi2Boolean logging) {
  if (type != fmi2CoSimulation) {
    if (callbacks && callbacks->logger)
      callbacks->logger(callbacks->componentEnvironment, name ? name : "", fmi2Error, "logStatusError", "%s",
                        "a cicada-exported FMU has no model exchange interface (co-simulation only)");
    return nullptr;
  }
  return ExportedComponent::Create(name, guid, resources, callbacks, logging != fmi2False);
}

CICADA_FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) { delete Of(c); }

CICADA_FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real start, fmi2Boolean,
                                                  fmi2Real) {
  return c ? Of(c)->SetupExperiment(start) : fmi2Error;
}
CICADA_FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return c ? Of(c)->EnterInitialization() : fmi2Error;
}
CICADA_FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return c ? Of(c)->ExitInitialization() : fmi2Error;
}
CICADA_FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) { return c ? Of(c)->Terminate() : fmi2Error; }
CICADA_FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) { return c ? Of(c)->Reset() : fmi2Error; }

CICADA_FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
  return c ? Of(c)->Get(vr, n, value, "Real") : fmi2Error;
}
CICADA_FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                             fmi2Integer value[]) {
  return GetAs(c, vr, n, value, "Integer");
}
CICADA_FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                             fmi2Boolean value[]) {
  return GetAs(c, vr, n, value, "Boolean");
}
CICADA_FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference[], size_t n, fmi2String[]) {
  return n == 0 && c ? fmi2OK : Unsupported(c, "fmi2GetString (the FMU has no String variable)");
}
CICADA_FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                          const fmi2Real value[]) {
  return c ? Of(c)->Set(vr, n, value, "Real") : fmi2Error;
}
CICADA_FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                             const fmi2Integer value[]) {
  return SetAs(c, vr, n, value, "Integer");
}
CICADA_FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                             const fmi2Boolean value[]) {
  return SetAs(c, vr, n, value, "Boolean");
}
CICADA_FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference[], size_t n, const fmi2String[]) {
  return n == 0 && c ? fmi2OK : Unsupported(c, "fmi2SetString (the FMU has no String variable)");
}

CICADA_FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate*) { return Unsupported(c, "fmi2GetFMUstate"); }
CICADA_FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate) { return Unsupported(c, "fmi2SetFMUstate"); }
CICADA_FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate*) { return Unsupported(c, "fmi2FreeFMUstate"); }
CICADA_FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate, size_t*) {
  return Unsupported(c, "fmi2SerializedFMUstateSize");
}
CICADA_FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate, fmi2Byte[], size_t) {
  return Unsupported(c, "fmi2SerializeFMUstate");
}
CICADA_FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte[], size_t, fmi2FMUstate*) {
  return Unsupported(c, "fmi2DeSerializeFMUstate");
}
CICADA_FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t,
                                                           const fmi2ValueReference[], size_t, const fmi2Real[],
                                                           fmi2Real[]) {
  return Unsupported(c, "fmi2GetDirectionalDerivative");
}

CICADA_FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,
                                                          const fmi2Integer[], const fmi2Real[]) {
  return Unsupported(c, "fmi2SetRealInputDerivatives");
}
CICADA_FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t,
                                                           const fmi2Integer[], fmi2Real[]) {
  return Unsupported(c, "fmi2GetRealOutputDerivatives");
}
CICADA_FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean) {
  return c ? Of(c)->DoStep(t, h) : fmi2Error;
}
CICADA_FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return Unsupported(c, "fmi2CancelStep (steps are synchronous)"); }

CICADA_FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status*) {
  return Unsupported(c, "fmi2GetStatus (steps are synchronous)");
}
CICADA_FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real* value) {
  if (!c || !value || kind != fmi2LastSuccessfulTime) return Unsupported(c, "fmi2GetRealStatus of this kind");
  *value = Of(c)->time();
  return fmi2OK;
}
CICADA_FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer*) {
  return Unsupported(c, "fmi2GetIntegerStatus");
}
CICADA_FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean* value) {
  if (!c || !value || kind != fmi2Terminated) return Unsupported(c, "fmi2GetBooleanStatus of this kind");
  *value = Of(c)->terminated() ? fmi2True : fmi2False;
  return fmi2OK;
}
CICADA_FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String*) {
  return Unsupported(c, "fmi2GetStringStatus");
}
