// FMI 3.0 calls: every numeric type has its own getter and setter; enumerations are Int64.
// Co-simulation is instantiated without event mode or early return, so a step is one doStep.
#include "backend.hpp"
#include "cicada/fmi/fmi3_functions.h"
#include "cicada/fmi/fmu_error.hpp"
#include "value_conversion.hpp"

namespace cicada::fmi {
namespace {

extern "C" void Fmi3LogMessage(fmi3InstanceEnvironment env, fmi3Status status,
                                 fmi3String category, fmi3String message) {
  static_cast<InstanceLog*>(env)->Add(static_cast<int>(status), category, message);
}

#define CICADA_FMI3_FIELD(name) name##TYPE* name = nullptr;
#define CICADA_FMI3_RESOLVE(name) f.name = reinterpret_cast<name##TYPE*>(lib.Function(#name));
#define CICADA_FMI3_TYPES(X) \
  X(Float32) X(Float64) X(Int8) X(UInt8) X(Int16) X(UInt16) X(Int32) X(UInt32) X(Int64) X(UInt64) X(Boolean) X(String)
#define CICADA_FMI3_ACCESSOR_FIELDS(T) CICADA_FMI3_FIELD(fmi3Get##T) CICADA_FMI3_FIELD(fmi3Set##T)
#define CICADA_FMI3_ACCESSOR_RESOLVE(T) CICADA_FMI3_RESOLVE(fmi3Get##T) CICADA_FMI3_RESOLVE(fmi3Set##T)

struct Fmi3Table {
  CICADA_FMI3_FIELD(fmi3InstantiateModelExchange) CICADA_FMI3_FIELD(fmi3InstantiateCoSimulation)
  CICADA_FMI3_FIELD(fmi3FreeInstance) CICADA_FMI3_FIELD(fmi3EnterInitializationMode)
  CICADA_FMI3_FIELD(fmi3ExitInitializationMode) CICADA_FMI3_FIELD(fmi3Terminate)
  CICADA_FMI3_FIELD(fmi3Reset) CICADA_FMI3_TYPES(CICADA_FMI3_ACCESSOR_FIELDS)
  CICADA_FMI3_FIELD(fmi3EnterEventMode) CICADA_FMI3_FIELD(fmi3UpdateDiscreteStates)
  CICADA_FMI3_FIELD(fmi3EnterContinuousTimeMode) CICADA_FMI3_FIELD(fmi3CompletedIntegratorStep)
  CICADA_FMI3_FIELD(fmi3SetTime) CICADA_FMI3_FIELD(fmi3SetContinuousStates)
  CICADA_FMI3_FIELD(fmi3GetContinuousStateDerivatives) CICADA_FMI3_FIELD(fmi3GetEventIndicators)
  CICADA_FMI3_FIELD(fmi3GetContinuousStates) CICADA_FMI3_FIELD(fmi3GetNominalsOfContinuousStates)
  CICADA_FMI3_FIELD(fmi3DoStep)
};

Fmi3Table Resolve(const FmuLibrary& lib, Interface i) {
  Fmi3Table f;
  CICADA_FMI3_RESOLVE(fmi3FreeInstance) CICADA_FMI3_RESOLVE(fmi3EnterInitializationMode)
  CICADA_FMI3_RESOLVE(fmi3ExitInitializationMode) CICADA_FMI3_RESOLVE(fmi3Terminate)
  CICADA_FMI3_RESOLVE(fmi3Reset) CICADA_FMI3_TYPES(CICADA_FMI3_ACCESSOR_RESOLVE)
  if (i == Interface::co_simulation) {
    CICADA_FMI3_RESOLVE(fmi3InstantiateCoSimulation) CICADA_FMI3_RESOLVE(fmi3DoStep)
    return f;
  }
  CICADA_FMI3_RESOLVE(fmi3InstantiateModelExchange)
  CICADA_FMI3_RESOLVE(fmi3EnterEventMode) CICADA_FMI3_RESOLVE(fmi3UpdateDiscreteStates)
  CICADA_FMI3_RESOLVE(fmi3EnterContinuousTimeMode) CICADA_FMI3_RESOLVE(fmi3CompletedIntegratorStep)
  CICADA_FMI3_RESOLVE(fmi3SetTime) CICADA_FMI3_RESOLVE(fmi3SetContinuousStates)
  CICADA_FMI3_RESOLVE(fmi3GetContinuousStateDerivatives) CICADA_FMI3_RESOLVE(fmi3GetEventIndicators)
  CICADA_FMI3_RESOLVE(fmi3GetContinuousStates) CICADA_FMI3_RESOLVE(fmi3GetNominalsOfContinuousStates)
  return f;
}

#define CICADA_FMI3_CALL(name, ...) Call{static_cast<int>(f_.name(c_, __VA_ARGS__)), #name}
#define CICADA_FMI3_CALL0(name) Call{static_cast<int>(f_.name(c_)), #name}

template <typename T, typename F>
Call SetAs(F* f, const char* name, fmi3Instance c, fmi3ValueReference vr, double x) {
  const T v = FromDouble<T>(x);
  return Call{static_cast<int>(f(c, &vr, 1, &v, 1)), name};
}
template <typename T, typename F>
Call GetAs(F* f, const char* name, fmi3Instance c, fmi3ValueReference vr, double& x) {
  T v{};
  const Call call{static_cast<int>(f(c, &vr, 1, &v, 1)), name};
  x = static_cast<double>(v);
  return call;
}

class Fmi3Backend final : public Backend {
 public:
  Fmi3Backend(const Fmu& fmu, Interface i, const std::string& name, InstanceLog* log)
      : lib_(fmu.Library(i)), f_(Resolve(*lib_, i)) {
    const std::string resources = ResourcesPath(fmu);
    const char* token = fmu.description().token.c_str();
    const char* function = i == Interface::co_simulation ? "fmi3InstantiateCoSimulation" : "fmi3InstantiateModelExchange";
    c_ = i == Interface::co_simulation
             ? f_.fmi3InstantiateCoSimulation(name.c_str(), token, resources.c_str(), false, true, false, false,
                                              nullptr, 0, log, Fmi3LogMessage, nullptr)
             : f_.fmi3InstantiateModelExchange(name.c_str(), token, resources.c_str(), false, true, log,
                                               Fmi3LogMessage);
    if (!c_) {
      const std::string said = log->SinceMark();
      throw FmuError(fmu.name() + ": " + function + " returned no instance (" +
                     (said.empty() ? "the FMU logged nothing; an instantiation token mismatch?" : "the FMU said: " + said) + ")");
    }
  }
  ~Fmi3Backend() override { f_.fmi3FreeInstance(c_); }

#define CICADA_FMI3_SET_CASE(kind, T, Name) \
  case VariableType::kind: return SetAs<T>(f_.fmi3Set##Name, "fmi3Set" #Name, c_, v.value_reference, x);
#define CICADA_FMI3_GET_CASE(kind, T, Name) \
  case VariableType::kind: return GetAs<T>(f_.fmi3Get##Name, "fmi3Get" #Name, c_, v.value_reference, x);
#define CICADA_FMI3_NUMERIC_CASES(CASE)                                                     \
  CASE(float64, fmi3Float64, Float64) CASE(float32, fmi3Float32, Float32)                   \
  CASE(int8, fmi3Int8, Int8) CASE(uint8, fmi3UInt8, UInt8) CASE(int16, fmi3Int16, Int16)    \
  CASE(uint16, fmi3UInt16, UInt16) CASE(int32, fmi3Int32, Int32)                            \
  CASE(uint32, fmi3UInt32, UInt32) CASE(int64, fmi3Int64, Int64)                            \
  CASE(uint64, fmi3UInt64, UInt64) CASE(enumeration, fmi3Int64, Int64)                      \
  CASE(boolean, fmi3Boolean, Boolean)

  Call SetValue(const Variable& v, double x) override {
    switch (v.type) {
      CICADA_FMI3_NUMERIC_CASES(CICADA_FMI3_SET_CASE)
      default: return Call{3, "fmi3Set (not a numeric variable)"};
    }
  }
  Call GetValue(const Variable& v, double& x) override {
    switch (v.type) {
      CICADA_FMI3_NUMERIC_CASES(CICADA_FMI3_GET_CASE)
      default: return Call{3, "fmi3Get (not a numeric variable)"};
    }
  }
  Call SetString(const Variable& v, const char* s) override {
    const fmi3ValueReference vr = v.value_reference;
    return CICADA_FMI3_CALL(fmi3SetString, &vr, 1, &s, 1);
  }
  Call GetString(const Variable& v, std::string& s) override {
    const fmi3ValueReference vr = v.value_reference;
    fmi3String out = nullptr;
    const Call c = CICADA_FMI3_CALL(fmi3GetString, &vr, 1, &out, 1);
    s = out ? out : "";
    return c;
  }
  Call SetFloat64(const std::uint32_t* vrs, std::size_t n, const double* x) override {
    return CICADA_FMI3_CALL(fmi3SetFloat64, vrs, n, x, n);
  }
  Call GetFloat64(const std::uint32_t* vrs, std::size_t n, double* x) override {
    return CICADA_FMI3_CALL(fmi3GetFloat64, vrs, n, x, n);
  }
  Call EnterInitializationMode(const Experiment& e) override {
    return CICADA_FMI3_CALL(fmi3EnterInitializationMode, e.tolerance.has_value(), e.tolerance.value_or(0.0),
                            e.start_time, e.stop_time.has_value(), e.stop_time.value_or(0.0));
  }
  Call ExitInitializationMode() override { return CICADA_FMI3_CALL0(fmi3ExitInitializationMode); }
  Call Terminate() override { return CICADA_FMI3_CALL0(fmi3Terminate); }
  Call Reset() override { return CICADA_FMI3_CALL0(fmi3Reset); }
  Call DoStep(double t, double h, bool& terminate_requested) override {
    fmi3Boolean event = false, stop = false, early = false;
    fmi3Float64 last = t;
    const Call c = CICADA_FMI3_CALL(fmi3DoStep, t, h, true, &event, &stop, &early, &last);
    terminate_requested = stop;
    return c;
  }
  Call SetTime(double t) override { return CICADA_FMI3_CALL(fmi3SetTime, t); }
  Call SetContinuousStates(const double* x, std::size_t n) override { return CICADA_FMI3_CALL(fmi3SetContinuousStates, x, n); }
  Call GetContinuousStates(double* x, std::size_t n) override { return CICADA_FMI3_CALL(fmi3GetContinuousStates, x, n); }
  Call GetDerivatives(double* dx, std::size_t n) override {
    return CICADA_FMI3_CALL(fmi3GetContinuousStateDerivatives, dx, n);
  }
  Call GetEventIndicators(double* z, std::size_t n) override { return CICADA_FMI3_CALL(fmi3GetEventIndicators, z, n); }
  Call GetNominalStates(double* x, std::size_t n) override {
    return CICADA_FMI3_CALL(fmi3GetNominalsOfContinuousStates, x, n);
  }
  Call EnterEventMode() override { return CICADA_FMI3_CALL0(fmi3EnterEventMode); }
  Call UpdateDiscreteStates(EventUpdate& u, bool& more) override {
    fmi3Boolean need = false, stop = false, nominals = false, values = false, defined = false;
    fmi3Float64 next = 0.0;
    const Call c = CICADA_FMI3_CALL(fmi3UpdateDiscreteStates, &need, &stop, &nominals, &values, &defined, &next);
    more = need;
    u.terminate_requested |= stop;
    u.nominals_changed |= nominals;
    u.states_changed |= values;
    if (defined) u.next_event_time = next;
    else u.next_event_time.reset();
    return c;
  }
  Call EnterContinuousTimeMode() override { return CICADA_FMI3_CALL0(fmi3EnterContinuousTimeMode); }
  Call CompletedIntegratorStep(bool& EnterEventMode, bool& terminate_requested) override {
    fmi3Boolean event = false, stop = false;
    const Call c = CICADA_FMI3_CALL(fmi3CompletedIntegratorStep, true, &event, &stop);
    EnterEventMode = event;
    terminate_requested = stop;
    return c;
  }

 private:
  std::shared_ptr<FmuLibrary> lib_;  // outlives c_
  Fmi3Table f_;
  fmi3Instance c_ = nullptr;
};

}  // namespace

std::unique_ptr<Backend> MakeFmi3Backend(const Fmu& fmu, Interface i, const std::string& name,
                                           InstanceLog* log) {
  return std::make_unique<Fmi3Backend>(fmu, i, name, log);
}

}  // namespace cicada::fmi
