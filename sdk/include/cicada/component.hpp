// cicada/component.hpp — what every C++ component shares: the host's logger, the exceptions that
// become statuses, and applying parameter values to the members a Spec bound them to.
#pragma once

#include <exception>
#include <utility>
#include <vector>
#include <stdexcept>
#include <new>
#include <string>

#include "cicada/abi.h"
#include "cicada/spec.hpp"

namespace cicada {

// Throw from a Do* method to reject a step (state unchanged): the host retries or marks the run
// diverged. Any other exception becomes CICADA_ERROR with its message.
struct Discard : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Component {
 public:
  virtual ~Component() = default;

  // To the host's logger, when the host struct create() got holds one (abi.h: a field counts
  // only if it ends within struct_size) and it is not NULL; otherwise the message is dropped.
  void Log(int32_t level, const std::string& message) const {
    if (host_ && CICADA_HAS_FIELD(host_, cicada_host_info, log) && host_->log)
      host_->log(log_ctx_, level, message.c_str());
  }

 private:
  template <class T> friend struct Instance;
  const cicada_host_info* host_ = nullptr;
  void* log_ctx_ = nullptr;
};

namespace detail {

// Lifecycle states shared by blocks and optimizers.
enum class State { Created, Configured, Running, Failed };

inline const char* StateName(State s) {
  switch (s) {
    case State::Created: return "created";
    case State::Configured: return "configured";
    case State::Running: return "running";
    case State::Failed: return "failed";
  }
  return "?";
}

// Sets one declared parameter from JSON, checking type, bounds and choices.
template <class T>
void ApplyParameter(T& obj, const typename Spec<T>::Param& p, const nlohmann::json& v) {
  auto where = [&] { return "parameter '" + p.name + "'"; };
  switch (p.type) {
    case ParamType::Real: {
      if (!v.is_number()) throw std::invalid_argument(where() + " must be a number");
      double x = v.get<double>();
      if (!(x >= p.lo && x <= p.hi))
        throw std::invalid_argument(where() + " = " + v.dump() + " is outside its bounds");
      obj.*(p.real) = x;
      break;
    }
    case ParamType::Integer: {
      if (!v.is_number()) throw std::invalid_argument(where() + " must be an integer");
      double x = v.get<double>();
      if (x != std::floor(x)) throw std::invalid_argument(where() + " must be a whole number");
      if (!(x >= p.lo && x <= p.hi))
        throw std::invalid_argument(where() + " = " + v.dump() + " is outside its bounds");
      obj.*(p.integer) = static_cast<int>(x);
      break;
    }
    case ParamType::Boolean:
      if (!v.is_boolean()) throw std::invalid_argument(where() + " must be true or false");
      obj.*(p.boolean) = v.get<bool>();
      break;
    case ParamType::String: {
      if (!v.is_string()) throw std::invalid_argument(where() + " must be a string");
      std::string s = v.get<std::string>();
      if (!p.choices.empty()) {
        bool ok = false;
        for (auto& c : p.choices) ok = ok || c == s;
        if (!ok) throw std::invalid_argument(where() + " = \"" + s + "\" is not one of its choices");
      }
      obj.*(p.text) = s;
      break;
    }
  }
}

// Sets a real vector parameter from JSON: an array of n numbers, or one number for all.
template <class T>
void ApplyVector(T& obj, const typename Spec<T>::Param& p, const nlohmann::json& v, int n) {
  auto where = [&] { return "parameter '" + p.name + "'"; };
  std::vector<double> x;
  if (v.is_number()) x.assign(n, v.get<double>());
  else if (v.is_array() && static_cast<int>(v.size()) == n)
    for (auto& e : v) {
      if (!e.is_number()) throw std::invalid_argument(where() + " must hold numbers");
      x.push_back(e.get<double>());
    }
  else throw std::invalid_argument(where() + " must be a number or an array of " + std::to_string(n));
  for (double e : x)
    if (!(e >= p.lo && e <= p.hi)) throw std::invalid_argument(where() + " has an element outside its bounds");
  obj.*(p.real_vector) = std::move(x);
}

// Sets a real, integer (rounded to the nearest) or boolean (true unless 0) parameter by value,
// the vectorised tuning path; a string is refused. Bounds are the host's to keep.
template <class T>
void ApplyNumber(T& obj, const typename Spec<T>::Param& p, double x) {
  if (p.type == ParamType::Real) {
    obj.*(p.real) = x;
  } else if (p.type == ParamType::Integer) {
    obj.*(p.integer) = static_cast<int>(std::lround(x));
  } else if (p.type == ParamType::Boolean) {
    obj.*(p.boolean) = x != 0.0;
  } else {
    throw std::invalid_argument("parameter '" + p.name + "' is a string; it cannot be set by value");
  }
}

// A size's value: its number, or the integer structural parameter it names. Structural only, so
// that no set_parameters can change a size after configure has laid out the buffers.
template <class T>
int ResolveSize(const T& obj, const Spec<T>& spec, const Size& s) {
  if (s.param.empty()) return s.value;
  for (auto& p : spec.parameters())
    if (p.name == s.param && p.type == ParamType::Integer && p.mutability == Mutability::Structural)
      return obj.*(p.integer);
  throw std::logic_error("a size refers to '" + s.param + "', which is not an integer structural parameter");
}

// Applies a JSON object of parameters; unknown names are refused, missing ones take defaults.
template <class T>
void Configure(T& obj, const Spec<T>& spec, const char* params_json) {
  nlohmann::json j = (params_json && *params_json) ? nlohmann::json::parse(params_json)
                                                  : nlohmann::json::object();
  if (!j.is_object()) throw std::invalid_argument("parameters must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (auto& p : spec.parameters()) known = known || p.name == it.key();
    if (!known) throw std::invalid_argument("unknown parameter '" + it.key() + "'");
  }
  for (auto& p : spec.parameters()) {  // scalars first: they size the vectors
    if (p.is_vector) continue;
    auto it = j.find(p.name);
    ApplyParameter(obj, p, it != j.end() ? *it : p.default_value);
  }
  for (auto& p : spec.parameters()) {
    if (!p.is_vector) continue;
    auto it = j.find(p.name);
    ApplyVector(obj, p, it != j.end() ? *it : p.default_value, ResolveSize(obj, spec, p.size));
  }
}

// Tunable slots: each scalar parameter one slot, each vector parameter one per element, in
// declaration order. set_parameters indexes these.
template <class T>
std::vector<std::pair<int, int>> ParameterSlots(const T& obj, const Spec<T>& spec) {
  std::vector<std::pair<int, int>> slots;
  const auto& ps = spec.parameters();
  for (size_t i = 0; i < ps.size(); ++i) {
    int n = ps[i].is_vector ? ResolveSize(obj, spec, ps[i].size) : 1;
    for (int e = 0; e < n; ++e) slots.emplace_back(static_cast<int>(i), ps[i].is_vector ? e : -1);
  }
  return slots;
}


}  // namespace detail

// What an opaque handle points to: the user's object plus the SDK's bookkeeping.
template <class T>
struct Instance {
  T obj;
  detail::State state = detail::State::Created;
  std::string error;
  std::string report;  // optimizers: the last report, valid until the next call
  std::string groups;  // blocks: the last tunable_groups answer
  std::vector<std::pair<int, int>> slots;  // blocks: tunable slot -> (parameter, element or -1)
  int nx = 0, nu = 0, ny = 0;
  int model_in = 0, model_out = 0;  // model services (ABI 1.4): widths from DoModelSizes
  bool configured = false;  // a configure has succeeded: there are parameters for reset to keep

  Instance(const cicada_host_info* host, void* log_ctx) {
    obj.host_ = host;
    obj.log_ctx_ = log_ctx;
  }

  // Records a failure; ERROR and FATAL also put the instance out of use until reset (configure
  // then returns it to CREATED itself, to be configured again).
  cicada_status Fail(cicada_status s, std::string message) {
    error = std::move(message);
    if (s == CICADA_ERROR || s == CICADA_FATAL) state = detail::State::Failed;
    return s;
  }
  // reset of a failed instance that no configure has succeeded on: back to CREATED, since there
  // are no parameters to keep (CONFIGURED would let init run unconfigured). True if it applied.
  bool ResetToCreated() {
    if (configured) return false;
    state = detail::State::Created;
    error.clear();
    return true;
  }
  cicada_status CallOrder(const char* call) {
    return Fail(CICADA_ERROR, std::string("call order: ") + call + " in state " +
                                  detail::StateName(state));
  }
  // Runs f, turning exceptions into statuses.
  template <class F>
  cicada_status Guard(F&& f) noexcept {
    try {
      f();
      return CICADA_OK;
    } catch (const Discard& e) {
      error = e.what();
      return CICADA_DISCARD;
    } catch (const std::bad_alloc&) {
      // Its what() is the library's ("std::bad_alloc"), which tells a user nothing.
      return Fail(CICADA_ERROR, "out of memory: an allocation inside this component failed");
    } catch (const std::exception& e) {
      return Fail(CICADA_ERROR, e.what());
    } catch (...) {
      return Fail(CICADA_ERROR, "unknown exception");
    }
  }
};

}  // namespace cicada
