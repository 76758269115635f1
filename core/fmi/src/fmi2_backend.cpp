// FMI 2.0 calls: Real, Integer (also enumerations) and Boolean are the numeric types.
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "backend.hpp"
#include "cicada/fmi/fmi2_functions.h"
#include "cicada/fmi/fmu_error.hpp"
#include "value_conversion.hpp"

namespace cicada::fmi {
namespace {

extern "C" void Fmi2LogMessage(fmi2ComponentEnvironment env, fmi2String, fmi2Status status,
                                 fmi2String category, fmi2String message, ...) {
  char text[2048];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message ? message : "", args);
  va_end(args);
  static_cast<InstanceLog*>(env)->Add(static_cast<int>(status), category, text);
}

extern "C" void* Fmi2Allocate(size_t n, size_t size) { return std::calloc(n, size); }
extern "C" void Fmi2Free(void* p) { std::free(p); }

#define CICADA_FMI2_FIELD(name) name##TYPE* name = nullptr;
#define CICADA_FMI2_RESOLVE(name) f.name = reinterpret_cast<name##TYPE*>(lib.Function(#name));

struct Fmi2Table {
  CICADA_FMI2_FIELD(fmi2Instantiate) CICADA_FMI2_FIELD(fmi2FreeInstance)
  CICADA_FMI2_FIELD(fmi2SetupExperiment) CICADA_FMI2_FIELD(fmi2EnterInitializationMode)
  CICADA_FMI2_FIELD(fmi2ExitInitializationMode) CICADA_FMI2_FIELD(fmi2Terminate)
  CICADA_FMI2_FIELD(fmi2Reset) CICADA_FMI2_FIELD(fmi2GetReal) CICADA_FMI2_FIELD(fmi2GetInteger)
  CICADA_FMI2_FIELD(fmi2GetBoolean) CICADA_FMI2_FIELD(fmi2GetString) CICADA_FMI2_FIELD(fmi2SetReal)
  CICADA_FMI2_FIELD(fmi2SetInteger) CICADA_FMI2_FIELD(fmi2SetBoolean) CICADA_FMI2_FIELD(fmi2SetString)
  CICADA_FMI2_FIELD(fmi2EnterEventMode) CICADA_FMI2_FIELD(fmi2NewDiscreteStates)
  CICADA_FMI2_FIELD(fmi2EnterContinuousTimeMode) CICADA_FMI2_FIELD(fmi2CompletedIntegratorStep)
  CICADA_FMI2_FIELD(fmi2SetTime) CICADA_FMI2_FIELD(fmi2SetContinuousStates)
  CICADA_FMI2_FIELD(fmi2GetDerivatives) CICADA_FMI2_FIELD(fmi2GetEventIndicators)
  CICADA_FMI2_FIELD(fmi2GetContinuousStates) CICADA_FMI2_FIELD(fmi2GetNominalsOfContinuousStates)
  CICADA_FMI2_FIELD(fmi2DoStep)
};

// The common functions, and those of the interface in use; a missing one is named.
Fmi2Table Resolve(const FmuLibrary& lib, Interface i) {
  Fmi2Table f;
  CICADA_FMI2_RESOLVE(fmi2Instantiate) CICADA_FMI2_RESOLVE(fmi2FreeInstance)
  CICADA_FMI2_RESOLVE(fmi2SetupExperiment) CICADA_FMI2_RESOLVE(fmi2EnterInitializationMode)
  CICADA_FMI2_RESOLVE(fmi2ExitInitializationMode) CICADA_FMI2_RESOLVE(fmi2Terminate)
  CICADA_FMI2_RESOLVE(fmi2Reset) CICADA_FMI2_RESOLVE(fmi2GetReal) CICADA_FMI2_RESOLVE(fmi2GetInteger)
  CICADA_FMI2_RESOLVE(fmi2GetBoolean) CICADA_FMI2_RESOLVE(fmi2GetString) CICADA_FMI2_RESOLVE(fmi2SetReal)
  CICADA_FMI2_RESOLVE(fmi2SetInteger) CICADA_FMI2_RESOLVE(fmi2SetBoolean) CICADA_FMI2_RESOLVE(fmi2SetString)
  if (i == Interface::co_simulation) {
    CICADA_FMI2_RESOLVE(fmi2DoStep)
    return f;
  }
  CICADA_FMI2_RESOLVE(fmi2EnterEventMode) CICADA_FMI2_RESOLVE(fmi2NewDiscreteStates)
  CICADA_FMI2_RESOLVE(fmi2EnterContinuousTimeMode) CICADA_FMI2_RESOLVE(fmi2CompletedIntegratorStep)
  CICADA_FMI2_RESOLVE(fmi2SetTime) CICADA_FMI2_RESOLVE(fmi2SetContinuousStates)
  CICADA_FMI2_RESOLVE(fmi2GetDerivatives) CICADA_FMI2_RESOLVE(fmi2GetEventIndicators)
  CICADA_FMI2_RESOLVE(fmi2GetContinuousStates) CICADA_FMI2_RESOLVE(fmi2GetNominalsOfContinuousStates)
  return f;
}

#define CICADA_FMI2_CALL(name, ...) Call{static_cast<int>(f_.name(c_, __VA_ARGS__)), #name}
#define CICADA_FMI2_CALL0(name) Call{static_cast<int>(f_.name(c_)), #name}

class Fmi2Backend final : public Backend {
 public:
  Fmi2Backend(const Fmu& fmu, Interface i, const std::string& name, InstanceLog* log)
      : lib_(fmu.Library(i)), f_(Resolve(*lib_, i)) {
    callbacks_ = {Fmi2LogMessage, Fmi2Allocate, Fmi2Free, nullptr, log};
    const std::string uri = FileUri(ResourcesPath(fmu));
    c_ = f_.fmi2Instantiate(name.c_str(), i == Interface::co_simulation ? fmi2CoSimulation : fmi2ModelExchange,
                            fmu.description().token.c_str(), uri.c_str(), &callbacks_, fmi2False, fmi2True);
    if (!c_) {
      const std::string said = log->SinceMark();
      throw FmuError(fmu.name() + ": fmi2Instantiate returned no instance (" +
                     (said.empty() ? "the FMU logged nothing; a GUID mismatch?" : "the FMU said: " + said) + ")");
    }
  }
  ~Fmi2Backend() override { f_.fmi2FreeInstance(c_); }

  Call SetValue(const Variable& v, double x) override {
    const fmi2ValueReference vr = v.value_reference;
    if (v.type == VariableType::float64) { const fmi2Real r = x; return CICADA_FMI2_CALL(fmi2SetReal, &vr, 1, &r); }
    if (v.type == VariableType::boolean) { const fmi2Boolean b = x != 0.0; return CICADA_FMI2_CALL(fmi2SetBoolean, &vr, 1, &b); }
    const fmi2Integer k = FromDouble<fmi2Integer>(x);
    return CICADA_FMI2_CALL(fmi2SetInteger, &vr, 1, &k);
  }
  Call GetValue(const Variable& v, double& x) override {
    const fmi2ValueReference vr = v.value_reference;
    if (v.type == VariableType::float64) return CICADA_FMI2_CALL(fmi2GetReal, &vr, 1, &x);
    if (v.type == VariableType::boolean) {
      fmi2Boolean b = 0;
      const Call c = CICADA_FMI2_CALL(fmi2GetBoolean, &vr, 1, &b);
      x = b ? 1.0 : 0.0;
      return c;
    }
    fmi2Integer k = 0;
    const Call c = CICADA_FMI2_CALL(fmi2GetInteger, &vr, 1, &k);
    x = k;
    return c;
  }
  Call SetString(const Variable& v, const char* s) override {
    const fmi2ValueReference vr = v.value_reference;
    return CICADA_FMI2_CALL(fmi2SetString, &vr, 1, &s);
  }
  Call GetString(const Variable& v, std::string& s) override {
    const fmi2ValueReference vr = v.value_reference;
    fmi2String out = nullptr;
    const Call c = CICADA_FMI2_CALL(fmi2GetString, &vr, 1, &out);
    s = out ? out : "";
    return c;
  }
  Call SetFloat64(const std::uint32_t* vrs, std::size_t n, const double* x) override {
    return CICADA_FMI2_CALL(fmi2SetReal, vrs, n, x);
  }
  Call GetFloat64(const std::uint32_t* vrs, std::size_t n, double* x) override {
    return CICADA_FMI2_CALL(fmi2GetReal, vrs, n, x);
  }
  Call EnterInitializationMode(const Experiment& e) override {
    const Call setup = CICADA_FMI2_CALL(fmi2SetupExperiment, e.tolerance.has_value(), e.tolerance.value_or(0.0),
                                        e.start_time, e.stop_time.has_value(), e.stop_time.value_or(0.0));
    if (setup.status > fmi2Warning) return setup;
    return CICADA_FMI2_CALL0(fmi2EnterInitializationMode);
  }
  Call ExitInitializationMode() override { return CICADA_FMI2_CALL0(fmi2ExitInitializationMode); }
  Call Terminate() override { return CICADA_FMI2_CALL0(fmi2Terminate); }
  Call Reset() override { return CICADA_FMI2_CALL0(fmi2Reset); }
  Call DoStep(double t, double h, bool& terminate_requested) override {
    terminate_requested = false;
    return CICADA_FMI2_CALL(fmi2DoStep, t, h, fmi2True);
  }
  Call SetTime(double t) override { return CICADA_FMI2_CALL(fmi2SetTime, t); }
  Call SetContinuousStates(const double* x, std::size_t n) override { return CICADA_FMI2_CALL(fmi2SetContinuousStates, x, n); }
  Call GetContinuousStates(double* x, std::size_t n) override { return CICADA_FMI2_CALL(fmi2GetContinuousStates, x, n); }
  Call GetDerivatives(double* dx, std::size_t n) override { return CICADA_FMI2_CALL(fmi2GetDerivatives, dx, n); }
  Call GetEventIndicators(double* z, std::size_t n) override { return CICADA_FMI2_CALL(fmi2GetEventIndicators, z, n); }
  Call GetNominalStates(double* x, std::size_t n) override {
    return CICADA_FMI2_CALL(fmi2GetNominalsOfContinuousStates, x, n);
  }
  Call EnterEventMode() override { return CICADA_FMI2_CALL0(fmi2EnterEventMode); }
  Call UpdateDiscreteStates(EventUpdate& u, bool& more) override {
    fmi2EventInfo info{};
    const Call c = CICADA_FMI2_CALL(fmi2NewDiscreteStates, &info);
    more = info.newDiscreteStatesNeeded != fmi2False;
    u.terminate_requested |= info.terminateSimulation != fmi2False;
    u.nominals_changed |= info.nominalsOfContinuousStatesChanged != fmi2False;
    u.states_changed |= info.valuesOfContinuousStatesChanged != fmi2False;
    if (info.nextEventTimeDefined) u.next_event_time = info.nextEventTime;
    else u.next_event_time.reset();
    return c;
  }
  Call EnterContinuousTimeMode() override { return CICADA_FMI2_CALL0(fmi2EnterContinuousTimeMode); }
  Call CompletedIntegratorStep(bool& EnterEventMode, bool& terminate_requested) override {
    fmi2Boolean event = fmi2False, stop = fmi2False;
    const Call c = CICADA_FMI2_CALL(fmi2CompletedIntegratorStep, fmi2True, &event, &stop);
    EnterEventMode = event != fmi2False;
    terminate_requested = stop != fmi2False;
    return c;
  }

 private:
  std::shared_ptr<FmuLibrary> lib_;  // outlives c_
  Fmi2Table f_;
  fmi2CallbackFunctions callbacks_{};  // the FMU may keep its address
  fmi2Component c_ = nullptr;
};

}  // namespace

std::unique_ptr<Backend> MakeFmi2Backend(const Fmu& fmu, Interface i, const std::string& name,
                                           InstanceLog* log) {
  return std::make_unique<Fmi2Backend>(fmu, i, name, log);
}

}  // namespace cicada::fmi
