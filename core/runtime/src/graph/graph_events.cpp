// The blocks' events (ABI 1.6) as one EventHooks for the graph's integrator: the indicators of
// every block that has them as one vector, every such block called at each event of the graph,
// the earliest of their time events. Each hook first evaluates the continuous blocks' outputs at
// (t, x), as the right-hand side does, so that the event blocks read their inputs there; the
// discrete blocks' outputs are held (an event does not make a controller step: it sees the event
// at its next sample hit, docs/decisions.md).
#include <algorithm>
#include <cmath>

#include "cicada/runtime/graph_instance.hpp"
#include "cicada/runtime/message_text.hpp"
#include "graph/live_block.hpp"

namespace cicada::runtime {

struct GraphEvents {
  using Live = GraphInstance::Live;

  static bool Has(const cicada_block_api* a) { return CICADA_HAS_FIELD(a, cicada_block_api, completed_step); }

  // The inputs of a block from the signals (Gather's copy).
  static double* Inputs(GraphInstance& g, int block) {
    double* u = g.inputs_.data() + g.u_offset_[block];
    for (const InputCopy& c : g.plan_.blocks[block].inputs)
      for (int j = 0; j < c.len; ++j) u[c.dst + j] = g.signals_[c.src + j];
    return u;
  }

  // A failed call: kept as Rhs keeps a refusal, so that Integrate names the block.
  static int Refused(GraphInstance& g, int block, cicada_status s, double t, const char* call) {
    const Live& l = g.live_[block];
    g.rhs_block_ = block, g.rhs_status_ = s < 0 ? s : CICADA_ERROR, g.rhs_t_ = t;
    g.rhs_message_ = std::string(call) + " failed: " + PluginMessage(l.api->last_error(l.handle));
    return -1;
  }

  static int ContinuousOutputs(GraphInstance& g, double t, const double* x) {
    for (int i : g.plan_.continuous_order) {
      const Live& l = g.live_[i];
      const PlannedBlock& b = *l.plan;
      const cicada_status s = l.api->output(l.handle, t, x + b.x_offset, b.nx, Inputs(g, i), b.nu,
                                            g.signals_.data() + b.y_offset, b.ny);
      if (s < 0) return Refused(g, i, s, t, "output");
    }
    return 0;
  }

  static int Indicators(void* ctx, double t, const double* x, double* z) {
    auto& g = *static_cast<GraphInstance*>(ctx);
    if (ContinuousOutputs(g, t, x) < 0) return -1;
    for (const GraphInstance::EventBlock& e : g.event_blocks_) {
      if (e.nz == 0) continue;
      const Live& l = g.live_[e.block];
      const PlannedBlock& b = *l.plan;
      const cicada_status s = l.api->event_indicators(l.handle, t, x + b.x_offset, b.nx, Inputs(g, e.block), b.nu,
                                                      z + e.z_offset, e.nz);
      if (s < 0) return Refused(g, e.block, s, t, "event_indicators");
    }
    return 0;
  }

  static int Event(void* ctx, double t, double* x, int kind, const int* roots, bool* changed) {
    auto& g = *static_cast<GraphInstance*>(ctx);
    if (ContinuousOutputs(g, t, x) < 0) return -1;
    *changed = false;
    for (const GraphInstance::EventBlock& e : g.event_blocks_) {
      const Live& l = g.live_[e.block];
      const PlannedBlock& b = *l.plan;
      int32_t mine = 0;
      const cicada_status s = l.api->event(l.handle, t, x + b.x_offset, b.nx, Inputs(g, e.block), b.nu, kind,
                                           e.nz > 0 ? roots + e.z_offset : nullptr, e.nz, &mine);
      if (s < 0) return Refused(g, e.block, s, t, "event");
      *changed = *changed || mine != 0;
    }
    return 0;
  }

  static int NextTime(void* ctx, double* t_next) {
    auto& g = *static_cast<GraphInstance*>(ctx);
    *t_next = HUGE_VAL;
    for (const GraphInstance::EventBlock& e : g.event_blocks_) {
      const Live& l = g.live_[e.block];
      if (!e.time_events) continue;
      double t = HUGE_VAL;
      const cicada_status s = l.api->time_event(l.handle, &t);
      if (s < 0) return Refused(g, e.block, s, g.plan_.t0, "time_event");
      if (std::isnan(t)) t = HUGE_VAL;  // no time event
      *t_next = std::min(*t_next, t);
    }
    return 0;
  }

  static int CompletedStep(void* ctx, double t, const double* x, bool* enter) {
    auto& g = *static_cast<GraphInstance*>(ctx);
    if (ContinuousOutputs(g, t, x) < 0) return -1;
    *enter = false;
    for (const GraphInstance::EventBlock& e : g.event_blocks_) {
      if (!e.step_hook) continue;
      const Live& l = g.live_[e.block];
      const PlannedBlock& b = *l.plan;
      int32_t wants = 0;
      const cicada_status s = l.api->completed_step(l.handle, t, x + b.x_offset, b.nx, Inputs(g, e.block), b.nu, &wants);
      if (s < 0) return Refused(g, e.block, s, t, "completed_step");
      *enter = *enter || wants != 0;
    }
    return 0;
  }
};

// A block has events when its table (1.6) has event_sizes and event, and event_sizes says it uses
// some. Only blocks with continuous states are asked: a discrete block's state is its own.
void GraphInstance::CollectEvents(IntegratorOptions& o) {
  int nz = 0;
  bool step_hooks = false;
  for (size_t i = 0; i < live_.size(); ++i) {
    const Live& l = live_[i];
    if (!GraphEvents::Has(l.api) || !l.api->event_sizes || !l.api->event || l.plan->nx == 0) continue;
    int32_t n = 0, uses = 0;
    if (l.api->event_sizes(l.handle, &n, &uses) < 0 || n < 0) n = 0, uses = 0;  // refused: none
    if (n > 0 && !l.api->event_indicators) n = 0;
    if (!(uses & CICADA_EVENT_TIME) || !l.api->time_event) uses &= ~CICADA_EVENT_TIME;
    if (!(uses & CICADA_EVENT_STEP) || !l.api->completed_step) uses &= ~CICADA_EVENT_STEP;
    if (n == 0 && uses == 0) continue;
    event_blocks_.push_back(EventBlock{static_cast<int>(i), n, nz, (uses & CICADA_EVENT_STEP) != 0,
                                       (uses & CICADA_EVENT_TIME) != 0});
    nz += n;
    step_hooks = step_hooks || (uses & CICADA_EVENT_STEP);
  }
  if (event_blocks_.empty()) return;
  event_hooks_.ctx = this;
  event_hooks_.n_indicators = nz;
  event_hooks_.step_hooks = step_hooks;
  event_hooks_.indicators = &GraphEvents::Indicators;
  event_hooks_.event = &GraphEvents::Event;
  event_hooks_.next_time = &GraphEvents::NextTime;
  event_hooks_.completed_step = &GraphEvents::CompletedStep;
  o.events = &event_hooks_;
}

}  // namespace cicada::runtime
