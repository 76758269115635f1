// The fmu plant's cicada_block_api table, written by hand. The SDK's trampolines
// (cicada/block.hpp) build a table from a class's static Spec<T>, whose ports and parameters are
// fixed at compile time; an FMU's come from its modelDescription.xml at configure, so this file
// keeps only what they do for every block: handle and length checks, the call-order state
// machine of block.h, and no exception crossing the C boundary.
#include <nlohmann/json.hpp>

#include <exception>
#include <new>
#include <string>

#include "cicada/block.h"
#include "fmu_plant.hpp"
#include "fmu_settings.hpp"

namespace {

using cicada::fmu_plant::FmuPlant;

enum class State { created, configured, running, failed };

struct Handle {
  FmuPlant plant;
  State state = State::created;
  bool configured_once = false;
  std::string error;
};

Handle* of(cicada_block b) { return reinterpret_cast<Handle*>(b); }

cicada_status call_order(Handle* h, const char* call) {
  static const char* names[] = {"created", "configured", "running", "failed"};
  h->error = std::string("call order: ") + call + " in state " + names[static_cast<int>(h->state)];
  return CICADA_ERROR;
}

// A running call's status: ERROR leaves the handle failed until reset (block.h).
cicada_status settle(Handle* h, cicada_status s) {
  if (s == CICADA_ERROR || s == CICADA_FATAL) h->state = State::failed;
  return s;
}

// f's status, with the plant's message when it is not OK; an exception becomes ERROR with its text.
template <class F>
cicada_status guarded(Handle* h, F&& f) {
  try {
    const cicada_status s = f();
    if (s != CICADA_OK) h->error = h->plant.error();
    return s;
  } catch (const std::exception& e) {
    h->error = e.what();
  } catch (...) {
    h->error = "unknown exception";
  }
  return CICADA_ERROR;
}

cicada_status lengths(Handle* h, const char* call) {
  h->error = std::string(call) + ": buffer lengths differ from the configured sizes (nx=" +
             std::to_string(h->plant.states()) + ", nu=" + std::to_string(h->plant.inputs()) +
             ", ny=" + std::to_string(h->plant.outputs()) + ")";
  h->state = State::failed;
  return CICADA_ERROR;
}

const char* describe() { return cicada::fmu_plant::static_descriptor(); }

cicada_status create(const cicada_host_info*, void*, cicada_block* out) {
  if (!out) return CICADA_ERROR;
  *out = reinterpret_cast<cicada_block>(new (std::nothrow) Handle);
  return *out ? CICADA_OK : CICADA_ERROR;
}

void destroy(cicada_block b) { delete of(b); }

const char* last_error(cicada_block b) { return b ? of(b)->error.c_str() : "null handle"; }

cicada_status configure(cicada_block b, const char* params_json) {
  Handle* h = of(b);
  if (!h) return CICADA_ERROR;
  if (h->state != State::created) return call_order(h, "configure");
  const cicada_status s = guarded(h, [&] {
    h->plant.configure(nlohmann::json::parse(params_json ? params_json : "{}"));
    return CICADA_OK;
  });
  if (s == CICADA_OK) h->state = State::configured, h->configured_once = true, h->error.clear();
  return s;  // a refusal leaves it created, for another configure
}

cicada_status set_parameters(cicada_block b, int32_t n, const int32_t* index, const double* value) {
  Handle* h = of(b);
  if (!h) return CICADA_ERROR;
  if (h->state != State::configured) return call_order(h, "set_parameters");
  if (n > 0 && (!index || !value)) return h->error = "set_parameters: null arrays", CICADA_ERROR;
  return guarded(h, [&] {
    for (int32_t i = 0; i < n; ++i) h->plant.set_parameter(index[i], value[i]);
    return CICADA_OK;
  });
}

cicada_status init(cicada_block b, double t0, double* x0, int32_t nx) {
  Handle* h = of(b);
  if (!h) return CICADA_ERROR;
  if (h->state != State::configured) return call_order(h, "init");
  if (nx != h->plant.states() || (nx > 0 && !x0))
    return h->error = "init: state length " + std::to_string(nx) + ", expected " + std::to_string(h->plant.states()),
           CICADA_ERROR;
  const cicada_status s = guarded(h, [&] { return h->plant.init(t0, x0); });
  if (s >= 0) h->state = State::running;
  else if (s != CICADA_DISCARD) h->state = State::failed;  // DISCARD: infeasible, still configured
  return s;
}

cicada_status output(cicada_block b, double t, const double* x, int32_t nx, const double* u, int32_t nu, double* y,
                     int32_t ny) {
  Handle* h = of(b);
  if (!h || h->state != State::running) return h ? call_order(h, "output") : CICADA_ERROR;
  if (nx != h->plant.states() || nu != h->plant.inputs() || ny != h->plant.outputs()) return lengths(h, "output");
  return settle(h, guarded(h, [&] { return h->plant.output(t, x, u, y); }));
}

cicada_status derivatives(cicada_block b, double t, const double* x, int32_t nx, const double* u, int32_t nu,
                          double* xdot) {
  Handle* h = of(b);
  if (!h || h->state != State::running) return h ? call_order(h, "derivatives") : CICADA_ERROR;
  if (nx != h->plant.states() || nu != h->plant.inputs()) return lengths(h, "derivatives");
  if (!h->plant.model_exchange()) return h->error = "derivatives: a co-simulation fmu has no states", CICADA_ERROR;
  return settle(h, guarded(h, [&] { return h->plant.derivatives(t, x, u, xdot); }));
}

cicada_status update(cicada_block b, double t, const double* u, int32_t nu) {
  Handle* h = of(b);
  if (!h || h->state != State::running) return h ? call_order(h, "update") : CICADA_ERROR;
  if (nu != h->plant.inputs()) return lengths(h, "update");
  return settle(h, guarded(h, [&] { return h->plant.update(t, u); }));
}

cicada_status reset(cicada_block b) {
  Handle* h = of(b);
  if (!h) return CICADA_ERROR;
  if (h->state == State::created) return call_order(h, "reset");
  h->state = h->configured_once ? State::configured : State::created;
  h->error.clear();
  return CICADA_OK;  // the FMI instance is kept: the next init resets it (or instantiates anew)
}

const char* configured_descriptor(cicada_block b) {
  Handle* h = of(b);
  if (!h) return nullptr;
  if (h->state != State::configured && h->state != State::running) {
    call_order(h, "configured_descriptor");
    return nullptr;
  }
  return h->plant.descriptor().c_str();
}

// Events (ABI 1.6), model exchange only: a co-simulation FMU handles its own.
cicada_status event_sizes(cicada_block b, int32_t* n_indicators, int32_t* uses) {
  Handle* h = of(b);
  if (!h || !n_indicators || !uses) return CICADA_ERROR;
  *n_indicators = *uses = 0;
  if (h->state != State::configured && h->state != State::running) return call_order(h, "event_sizes");
  if (!h->plant.model_exchange()) return CICADA_OK;
  *n_indicators = h->plant.event_indicators();
  *uses = CICADA_EVENT_TIME | (h->plant.needs_completed_step() ? CICADA_EVENT_STEP : 0);
  return CICADA_OK;
}

// A running model-exchange call's checks: state, lengths (nz < 0: not checked).
cicada_status running_me(Handle* h, const char* call, int32_t nx, int32_t nu, int32_t nz) {
  if (!h) return CICADA_ERROR;
  if (h->state != State::running) return call_order(h, call);
  if (!h->plant.model_exchange()) return h->error = std::string(call) + ": a co-simulation fmu has no events", CICADA_ERROR;
  if (nx != h->plant.states() || nu != h->plant.inputs() || (nz >= 0 && nz != h->plant.event_indicators()))
    return lengths(h, call);
  return CICADA_OK;
}

cicada_status event_indicators(cicada_block b, double t, const double* x, int32_t nx, const double* u, int32_t nu,
                               double* z, int32_t nz) {
  Handle* h = of(b);
  const cicada_status c = running_me(h, "event_indicators", nx, nu, nz);
  if (c != CICADA_OK) return c;
  return settle(h, guarded(h, [&] { return h->plant.indicators(t, x, u, z); }));
}

cicada_status event(cicada_block b, double t, double* x, int32_t nx, const double* u, int32_t nu, int32_t,
                    const int32_t*, int32_t nz, int32_t* states_changed) {
  Handle* h = of(b);
  const cicada_status c = running_me(h, "event", nx, nu, nz);
  if (c != CICADA_OK) return c;
  if (!states_changed) return h->error = "event: null states_changed", CICADA_ERROR;
  bool changed = false;
  const cicada_status s = settle(h, guarded(h, [&] { return h->plant.event(t, x, u, &changed); }));
  *states_changed = changed ? 1 : 0;
  return s;
}

cicada_status time_event(cicada_block b, double* t_next) {
  Handle* h = of(b);
  if (!h || !t_next) return CICADA_ERROR;
  if (h->state != State::running) return call_order(h, "time_event");
  *t_next = h->plant.next_time_event();
  return CICADA_OK;
}

cicada_status completed_step(cicada_block b, double t, const double* x, int32_t nx, const double* u, int32_t nu,
                             int32_t* enter_event) {
  Handle* h = of(b);
  const cicada_status c = running_me(h, "completed_step", nx, nu, -1);
  if (c != CICADA_OK) return c;
  if (!enter_event) return h->error = "completed_step: null enter_event", CICADA_ERROR;
  bool enter = false;
  const cicada_status s = settle(h, guarded(h, [&] { return h->plant.completed_step(t, x, u, &enter); }));
  *enter_event = enter ? 1 : 0;
  return s;
}

const cicada_block_api kApi = {
    sizeof(cicada_block_api), CICADA_ABI_VERSION, "fmu", CICADA_KIND_PLANT, 0,
    &describe, &create, &destroy, &last_error, &configure, &set_parameters, &init,
    &output, &derivatives, &update, &reset,
    nullptr /* step */, nullptr /* tunable_groups: the descriptor's */, nullptr /* advance */,
    nullptr /* jacobian_pattern: dense */,
    nullptr, nullptr, nullptr, nullptr, nullptr /* model services */, nullptr /* bind_models */,
    &configured_descriptor,
    &event_sizes, &event_indicators, &event, &time_event, &completed_step};

}  // namespace

// The library's one export, negotiated as CICADA_PLUGIN's (cicada/plugin.hpp) but listing this
// hand-written table.
extern "C" CICADA_EXPORT cicada_status cicada_plugin_entry(const cicada_host_info* host, cicada_plugin_info* info) {
  if (!host || !info || !CICADA_HAS_FIELD(info, cicada_plugin_info, optimizers)) return CICADA_FATAL;
  static const char* refusal = "plugin 'fmu': the host speaks no ABI version this plugin does";
  if (!CICADA_HAS_FIELD(host, cicada_host_info, log)) return CICADA_FATAL;
  const uint32_t chosen = cicada_abi_choose(host->abi_min_version, host->abi_version);
  if (chosen == 0) {
    if (CICADA_HAS_FIELD(info, cicada_plugin_info, message)) info->message = refusal;
    return CICADA_FATAL;
  }
  static const cicada_block_api* blocks[] = {&kApi};
  info->abi_version = chosen;
  info->plugin_name = "fmu";
  info->n_blocks = 1;
  info->n_optimizers = 0;
  info->blocks = blocks;
  info->optimizers = nullptr;
  return CICADA_OK;
}
