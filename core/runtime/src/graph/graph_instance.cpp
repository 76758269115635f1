#include "cicada/runtime/graph_instance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "cicada/runtime/message_text.hpp"
#include "simulation/jacobian_pattern.hpp"
#include "graph/live_block.hpp"
#include "graph/model_service.hpp"

namespace cicada::runtime {

namespace {

// A component's last_error as the runtime keeps it: escaped and cut (message_text.hpp) where it
// is taken, since a failure's message is stored (the outcome, the failed candidates) and a plugin
// that wrote megabytes per step must not make the run hold them.
template <class Live>
std::string LastError(const Live& l) {
  return PluginMessage(l.api->last_error(l.handle));
}

enum { kNoObserver, kFusedObserver, kVirtualObserver };

// Signals are stored padded with zeros to a multiple of 4 and at least kSumWidth, so that the
// divergence test below reads whole blocks of them.
constexpr int kSumWidth = 8;
int PaddedSignals(int n) { return std::max(kSumWidth, (n + 3) & ~3); }

// True when all n values are finite. A sum is finite when all its terms are, whatever the order of
// the additions (an overflow of finite terms is a false alarm, which CheckSignals rescans), so it
// is taken as a tree over the zero-padded vector: no loop and short dependency chains for the
// small graphs whose per-step cost this matters for (every instruction counts there), four
// independent partial sums beyond.
inline bool AllFinite(const double* v, int n) {
  double sum;
  if (__builtin_expect(n <= 4, 1)) {
    sum = (v[0] + v[1]) + (v[2] + v[3]);
  } else if (__builtin_expect(n <= 6, 1)) {
    sum = ((v[0] + v[1]) + (v[2] + v[3])) + (v[4] + v[5]);
  } else if (__builtin_expect(n <= kSumWidth, 1)) {
    sum = ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
  } else {
    double a = 0, b = 0, c = 0, d = 0;
    for (const double* end = v + ((n + 3) & ~3); v != end; v += 4) a += v[0], b += v[1], c += v[2], d += v[3];
    sum = (a + b) + (c + d);
  }
  return sum - sum == 0.0;
}
}  // namespace


GraphInstance::GraphInstance(const Plan& plan) : plan_(plan) {
  live_.resize(plan.blocks.size());
  int u_total = 0;
  for (auto& b : plan.blocks) u_offset_.push_back(u_total), u_total += b.nu;
  signals_.assign(PaddedSignals(plan.n_signals), 0.0);  // the padding stays 0
  states_.assign(plan.n_states, 0.0);
  inputs_.assign(u_total, 0.0);
  CreateBlocks();
  BatchTunables();
  BuildProgram();
  CollectSafeRanges();
  if (plan.n_states > 0) {
    IntegratorOptions o;
    o.rtol = plan.rtol;
    o.atol = plan.atol;
    o.max_step = plan.max_step;
    o.max_order = plan.max_order;
    ChooseLinearSolver(o);
    CollectEvents(o);
    integrator_ = MakeIntegrator(plan.integrator, plan.n_states, &GraphInstance::RhsThunk, this, o, plan.dt);
  }
}

// Creates and configures every block (and binds its models); on a failure destroys those created
// and throws RunError, so a half-built instance never escapes the constructor.
void GraphInstance::CreateBlocks() {
  try {
    for (size_t i = 0; i < plan_.blocks.size(); ++i) {
      const PlannedBlock& b = plan_.blocks[i];
      Live& l = live_[i];
      l.api = b.factory->api;
      l.plan = &b;
      // The log context names the component: the plan outlives this instance.
      void* log_ctx = const_cast<char*>(b.name.c_str());
      if (l.api->create(PluginRegistry::HostInfo(), log_ctx, &l.handle) < 0 || !l.handle)
        throw RunError("component '" + b.name + "' (" + l.api->name + "): create failed");
      std::string params = b.params.dump();
      if (l.api->configure(l.handle, params.c_str()) < 0)
        throw RunError("component '" + b.name + "' (" + l.api->name + "): configure failed: " +
                       LastError(l));
      if (!b.models.empty()) BindModels(static_cast<int>(i));
    }
  } catch (...) {
    for (auto& l : live_)
      if (l.handle) l.api->destroy(l.handle);
    throw;
  }
}

// The tunables grouped by block, in first-appearance order, so each block gets one vectorised
// set_parameters call per candidate.
void GraphInstance::BatchTunables() {
  for (size_t t = 0; t < plan_.tunables.size(); ++t) {
    const Tunable& tu = plan_.tunables[t];
    TunableBatch* batch = nullptr;
    for (auto& tb : tunable_batches_)
      if (tb.block == tu.block) batch = &tb;
    if (!batch) {
      tunable_batches_.push_back(TunableBatch{tu.block, {}, {}, {}});
      batch = &tunable_batches_.back();
    }
    batch->index.push_back(tu.param);
    batch->slot.push_back((int)t);
    batch->values.push_back(tu.initial);
  }
}

// One range element per signal a block declares a safe range on, and n_finite_, how far the
// finiteness test must look.
void GraphInstance::CollectSafeRanges() {
  for (size_t i = 0; i < plan_.blocks.size(); ++i)
    for (const SafeRangeCheck& r : plan_.blocks[i].ranges) {
      for (int j = 0; j < r.len; ++j) range_elements_.push_back(RangeElement{signals_.data() + r.offset + j, r.lo, r.hi});
    }
  // The finiteness test can stop after the last signal that no finite safe range covers: the
  // range test below fails for NaN and for infinities too.
  // The model slots' signals (after the blocks') are the host's own records, not outputs.
  std::vector<bool> covered(plan_.n_signals, false);
  for (const RangeElement& e : range_elements_)
    if (std::isfinite(e.lo) && std::isfinite(e.hi)) covered[e.v - signals_.data()] = true;
  n_finite_ = 0;
  for (int i = 0; i < plan_.n_block_signals; ++i)
    if (!covered[i]) n_finite_ = i + 1;
}

// The block's models (ABI 1.4): created and configured here, each with its two signals, and bound
// to the configured block. Validation has checked all of this; a failure now is a RunError.
void GraphInstance::BindModels(int block) {
  Live& l = live_[block];
  const PlannedBlock& b = *l.plan;
  std::vector<cicada_model_ref> refs;
  for (const PlannedModel& m : b.models) {
    try {
      l.models.push_back(std::make_unique<ModelService>(m));
    } catch (const std::exception& e) {
      throw RunError("component '" + b.name + "': " + e.what());
    }
    ModelService& s = *l.models.back();
    if (s.inputs() != m.n_inputs || s.outputs() != m.n_outputs)
      throw RunError("component '" + b.name + "': model slot '" + m.slot + "' takes " + std::to_string(m.n_inputs) +
                     " input(s) and " + std::to_string(m.n_outputs) + " output(s); its model has " +
                     std::to_string(s.inputs()) + " and " + std::to_string(s.outputs()));
    s.SetSignals(signals_.data() + m.centres_signal, signals_.data() + m.rmse_signal);
    refs.push_back(s.Ref());
  }
  if (!CICADA_HAS_FIELD(l.api, cicada_block_api, bind_models) || !l.api->bind_models)
    throw RunError("component '" + b.name + "' (" + l.api->name + ") declares model slots but has no bind_models");
  if (l.api->bind_models(l.handle, static_cast<int32_t>(refs.size()), refs.data()) < 0)
    throw RunError("component '" + b.name + "' (" + l.api->name + ") refuses its models: " + LastError(l));
}

// CVODE's linear solver (plan.linear_solver): sparse when every stateful block gives its
// Jacobian pattern (auto) or when asked (then a block without one is an error), else dense.
void GraphInstance::ChooseLinearSolver(IntegratorOptions& o) {
  if (plan_.integrator != "cvode") return;
  linear_solver_ = "dense";
  if (plan_.linear_solver == "dense") return;
  std::vector<const cicada_block_api*> apis;
  std::vector<cicada_block> handles;
  for (const Live& l : live_) apis.push_back(l.api), handles.push_back(l.handle);
  JacobianPattern p;
  std::string why_not;
  try {
    if (!GraphJacobianPattern(plan_, apis, handles, &p, &why_not)) {
      if (plan_.linear_solver == "sparse")
        throw RunError("simulation.linear_solver = \"sparse\" needs a Jacobian pattern from every block with "
                       "continuous states: " + why_not);
      return;
    }
  } catch (...) {
    for (auto& l : live_)
      if (l.handle) l.api->destroy(l.handle), l.handle = nullptr;
    throw;
  }
  o.jacobian_col_ptr = std::move(p.col_ptr);
  o.jacobian_rows = std::move(p.rows);
  linear_solver_ = "sparse";
}

GraphInstance::~GraphInstance() {
  for (auto& l : live_)
    if (l.handle) l.api->destroy(l.handle);
}

// Which blocks' outputs reach, directly or through other blocks, a block with continuous states.
std::vector<bool> GraphInstance::ReachesStates() const {
  const int n = static_cast<int>(plan_.blocks.size());
  std::vector<bool> reaches(n, false);
  std::vector<int> todo;
  for (int j = 0; j < n; ++j)
    if (plan_.blocks[j].nx > 0) reaches[j] = true, todo.push_back(j);
  while (!todo.empty()) {  // walk the connections backwards from the stateful blocks
    const int j = todo.back();
    todo.pop_back();
    for (const InputCopy& c : plan_.blocks[j].inputs)
      if (c.src_block >= 0 && !reaches[c.src_block]) reaches[c.src_block] = true, todo.push_back(c.src_block);
  }
  return reaches;
}

namespace {

// The signal index where a block's inputs can be read in place, or -1: every input element
// driven, from one run of signals in port order, none of them the block's own outputs.
int InPlaceBase(const PlannedBlock& b, int n_signals) {
  int connected = 0;
  bool in_place = b.nu > 0;
  const int base = b.inputs.empty() ? 0 : b.inputs.front().src - b.inputs.front().dst;
  for (const InputCopy& c : b.inputs) {
    connected += c.len;
    in_place = in_place && c.src - c.dst == base;
  }
  in_place = in_place && connected == b.nu && base >= 0 && base + b.nu <= n_signals &&
             (base + b.nu <= b.y_offset || base >= b.y_offset + b.ny);
  return in_place ? base : -1;
}

// Appends the (u_all index, signal index) copies of a block's feedthrough inputs, or of the others.
void QueueCopies(const PlannedBlock& b, int u_offset, bool feedthrough, std::vector<std::pair<int, int>>& copies) {
  for (const InputCopy& c : b.inputs)
    if (c.feedthrough == feedthrough)
      for (int j = 0; j < c.len; ++j) copies.emplace_back(u_offset + c.dst + j, c.src + j);
}

}  // namespace

// One block's op before its copies are placed: the op, and its copies as index ranges (the copy
// vector must not move once ops point into it).
struct GraphInstance::PendingOp {
  Op op;
  int out_begin, out_end, upd_begin, upd_end;
};

void GraphInstance::BuildProgram() {
  const std::vector<bool> reaches_states = ReachesStates();
  std::vector<PendingOp> pending;
  std::vector<std::pair<int, int>> copies;  // (u_all index, signal index)
  for (int i : plan_.order) pending.push_back(PlanOp(i, reaches_states[i], copies));
  KeepUpdateForReaders(pending);
  PlaceOps(pending, copies);
}

// The op of block i: its calls and buffers, which of step and advance it uses, and its copies.
GraphInstance::PendingOp GraphInstance::PlanOp(int i, bool reaches_states, std::vector<std::pair<int, int>>& copies) {
  const PlannedBlock& b = plan_.blocks[i];
  const Live& l = live_[i];
  PendingOp p{};
  Op& o = p.op;
  o.block = i;
  o.handle = l.handle;
  o.output = l.api->output;
  o.update = l.api->update;
  o.x = states_.data() + b.x_offset;
  o.y = signals_.data() + b.y_offset;
  o.nx = b.nx;
  o.nu = b.nu;
  o.ny = b.ny;
  o.discrete = !b.continuous;
  o.restarts = o.discrete && reaches_states;
  o.period = b.continuous ? 1 : b.period_steps;
  const int base = InPlaceBase(b, plan_.n_signals);
  const bool in_place = base >= 0;
  o.u = in_place ? signals_.data() + base : inputs_.data() + u_offset_[i];
  p.out_begin = static_cast<int>(copies.size());
  if (!in_place) QueueCopies(b, u_offset_[i], true, copies);
  p.out_end = p.upd_begin = static_cast<int>(copies.size());
  if (!in_place) QueueCopies(b, u_offset_[i], false, copies);
  p.upd_end = static_cast<int>(copies.size());
  // step: every connected input is read by the output pass (the unconnected ones, fed from
  // outside, are in place before it), so output and update see the same u.
  size_t feedthrough = 0;  // how many of the input connections are feedthrough
  for (const InputCopy& c : b.inputs) feedthrough += c.feedthrough;
  const bool has_step = CICADA_HAS_FIELD(l.api, cicada_block_api, step) && l.api->step;
  o.step = (has_step && !b.continuous && feedthrough == b.inputs.size() && b.nu > 0) ? l.api->step : nullptr;
  // advance computes the output at t_{k+1} from u(t_k): only for a block whose outputs read no
  // input by declaration, connected or not (an unconnected one is fed at t_{k+1} too late).
  const bool has_advance = CICADA_HAS_FIELD(l.api, cicada_block_api, advance) && l.api->advance;
  o.advance = (has_advance && !b.continuous && b.period_steps == 1 && !b.feedthrough) ? l.api->advance : nullptr;
  o.s_handle = o.handle;
  o.s_u = o.u;
  o.s_y = o.y;
  o.s_nu = o.nu;
  o.s_ny = o.ny;
  return p;
}

// An advancing block writes its next output while others may still read signals of this step
// in their own advance: one that reads another's (or its own) output keeps update + output.
void GraphInstance::KeepUpdateForReaders(std::vector<PendingOp>& pending) const {
  for (PendingOp& p : pending) {
    if (!p.op.advance) continue;
    // The integrator re-evaluates continuous blocks' outputs at its stages, so after it they no
    // longer hold u(t_k): a reader of one keeps update + output (a delay on a plant's output).
    for (const PlannedBlock& src : plan_.blocks)
      if (src.continuous && plan_.n_states > 0)
        for (const InputCopy& c : plan_.blocks[p.op.block].inputs)
          if (c.src < src.y_offset + src.ny && c.src + c.len > src.y_offset) p.op.advance = nullptr;
    for (const PendingOp& q : pending) {
      if (!q.op.advance) continue;
      const PlannedBlock& src = plan_.blocks[q.op.block];
      for (const InputCopy& c : plan_.blocks[p.op.block].inputs)
        if (c.src < src.y_offset + src.ny && c.src + c.len > src.y_offset) p.op.advance = nullptr;
    }
  }
}

// The copies as pointers, and each op into its pass: advance, or output (and update unless step).
void GraphInstance::PlaceOps(const std::vector<PendingOp>& pending, const std::vector<std::pair<int, int>>& copies) {
  copies_.reserve(copies.size());
  for (auto [dst, src] : copies) copies_.push_back(Copy{inputs_.data() + dst, signals_.data() + src});
  const Copy* c0 = copies_.data();
  for (const PendingOp& p : pending) {
    Op o = p.op;
    if (o.advance) {  // update copies before the call; nothing to copy for its output
      o.copy_begin = c0 + p.upd_begin;
      o.copy_end = c0 + p.upd_end;
      adv_ops_.push_back(o);
      continue;
    }
    o.copy_begin = c0 + p.out_begin;
    o.copy_end = c0 + p.out_end;
    out_ops_.push_back(o);
    if (o.discrete && !o.step) {
      o.copy_begin = c0 + p.upd_begin;
      o.copy_end = c0 + p.upd_end;
      upd_ops_.push_back(o);
    }
  }
}

void GraphInstance::SetTunables(const double* values) {
  for (auto& tb : tunable_batches_)
    for (size_t i = 0; i < tb.slot.size(); ++i) tb.values[i] = values[tb.slot[i]];
}

inline void GraphInstance::Gather(int block) {
  double* u = inputs_.data() + u_offset_[block];
  for (const InputCopy& c : plan_.blocks[block].inputs)
    for (int j = 0; j < c.len; ++j) u[c.dst + j] = signals_[c.src + j];
}

Outcome GraphInstance::Fail(Outcome::Reason r, double t, int block, const std::string& what) {
  Outcome o;
  o.reason = r;
  o.t_reached = t;
  if (block >= 0) o.component = plan_.blocks[block].name;
  std::string who = block >= 0 ? "component '" + plan_.blocks[block].name + "'" : "";
  // A failure's message is printed alone, as the run's error (exit 1): it says when.
  if (r == Outcome::Failed) {
    char when[48];
    std::snprintf(when, sizeof when, "%sat t = %.10g", who.empty() ? "" : " ", t);
    who += when;
  }
  o.message = who.empty() ? what : who + ": " + what;
  return o;
}

std::string GraphInstance::ElementName(int block, int i) const {
  const PlannedBlock& b = plan_.blocks[block];
  int off = b.y_offset;
  for (size_t p = 0; p < b.output_sizes.size(); ++p) {
    const int size = b.output_sizes[p];
    if (i < off + size) {
      const std::string n = b.name + "." + b.descriptor->outputs[p].name;
      return size > 1 ? n + "[" + std::to_string(i - off) + "]" : n;
    }
    off += size;
  }
  return b.name + ".?";
}

int GraphInstance::StateOwner(int i) const {
  for (size_t j = 0; j < plan_.blocks.size(); ++j)
    if (i >= plan_.blocks[j].x_offset && i < plan_.blocks[j].x_offset + plan_.blocks[j].nx) return static_cast<int>(j);
  return -1;
}

std::string GraphInstance::StateName(int i) const {
  const int owner = StateOwner(i);
  if (owner < 0) return "x[" + std::to_string(i) + "]";
  const PlannedBlock& b = plan_.blocks[owner];
  return "state " + std::to_string(i - b.x_offset + 1) + " of " + std::to_string(b.nx);
}

int GraphInstance::RhsThunk(void* ctx, double t, const double* x, double* xdot) {
  return static_cast<GraphInstance*>(ctx)->Rhs(t, x, xdot);
}

int GraphInstance::Rhs(double t, const double* x, double* xdot) {
  ++rhs_evals_;
  // A stop ends the integration here: one major step may take the integrator arbitrarily many
  // evaluations (a tiny max_step), so its own steps are where a signal must be seen.
  if (__builtin_expect(StopRequested(), 0)) return -1;
  for (int i : plan_.continuous_order) {
    const Live& l = live_[i];
    const PlannedBlock& b = *l.plan;
    Gather(i);
    cicada_status s = l.api->output(l.handle, t, x + b.x_offset, b.nx, inputs_.data() + u_offset_[i], b.nu,
                                    signals_.data() + b.y_offset, b.ny);
    if (s < 0) {
      rhs_block_ = i, rhs_status_ = s, rhs_message_ = LastError(l), rhs_t_ = t;
      return s == CICADA_DISCARD ? 1 : -1;
    }
  }
  for (int i : plan_.continuous_order) {
    const Live& l = live_[i];
    const PlannedBlock& b = *l.plan;
    if (b.nx == 0) continue;
    Gather(i);
    cicada_status s = l.api->derivatives(l.handle, t, x + b.x_offset, b.nx, inputs_.data() + u_offset_[i],
                                         b.nu, xdot + b.x_offset);
    if (s < 0) {
      rhs_block_ = i, rhs_status_ = s, rhs_message_ = LastError(l), rhs_t_ = t;
      return s == CICADA_DISCARD ? 1 : -1;
    }
  }
  for (int i = 0; i < plan_.n_states; ++i)
    if (!std::isfinite(xdot[i])) return BlameDerivative(xdot);
  return 0;
}

int GraphInstance::BlameDerivative(const double* xdot) {
  rhs_status_ = CICADA_DISCARD;
  // A continuous block's output that went bad at this stage explains its readers' derivatives:
  // name the first one in evaluation order.
  for (int i : plan_.continuous_order) {
    const PlannedBlock& b = plan_.blocks[i];
    for (int j = b.y_offset; j < b.y_offset + b.ny; ++j)
      if (!std::isfinite(signals_[j])) {
        rhs_block_ = i;
        rhs_message_ = "non-finite output " + ElementName(i, j) + " = " + std::to_string(signals_[j]);
        return 1;
      }
  }
  for (int i = 0; i < plan_.n_states; ++i)
    if (!std::isfinite(xdot[i])) {
      rhs_block_ = StateOwner(i);
      rhs_message_ = "non-finite derivative of " + StateName(i) + " = " + std::to_string(xdot[i]);
      break;
    }
  return 1;
}

// Only after the loop's test flagged a step: a re-scan in evaluation order (the advancing blocks
// first, they wrote this step's outputs at the end of the last one), so the block that produced
// the bad value is named, not the first of its readers in the config.
Outcome GraphInstance::CheckSignals(double t) {
  for (const std::vector<Op>* ops : {&adv_ops_, &out_ops_})
    for (const Op& o : *ops) {
      Outcome r = CheckBlock(o.block, t);
      if (r.reason != Outcome::Completed) return r;
    }
  return Outcome{};
}

Outcome GraphInstance::CheckBlock(int block, double t) {
  const PlannedBlock& b = plan_.blocks[block];
  for (int i = b.y_offset; i < b.y_offset + b.ny; ++i)
    if (!std::isfinite(signals_[i]))
      return Fail(Outcome::Diverged, t, block, "non-finite output " + ElementName(block, i) + " = " + std::to_string(signals_[i]));
  for (const SafeRangeCheck& r : b.ranges)
    for (int j = 0; j < r.len; ++j) {
      const double v = signals_[r.offset + j];
      if (v < r.lo || v > r.hi)
        return Fail(Outcome::Diverged, t, block, ElementName(block, r.offset + j) + " = " + std::to_string(v) +
                                                     " left its safe range [" + std::to_string(r.lo) + ", " +
                                                     std::to_string(r.hi) + "]");
    }
  return Outcome{};
}

Outcome GraphInstance::Integrate(long k, double t, bool restart) {
  if (restart && k > 0) integrator_->Restart(t, states_.data());
  rhs_block_ = -1;
  rhs_status_ = 0;
  rhs_message_.clear();
  if (integrator_->Advance(plan_.t0 + (k + 1) * plan_.dt, states_.data()) < 0) {
    ThrowIfStopRequested();  // Rhs refused because of a stop: not a failure of the run
    if (rhs_status_ < 0 && rhs_status_ != CICADA_DISCARD) return Fail(Outcome::Failed, rhs_t_, rhs_block_, rhs_message_);
    std::string why = integrator_->message();
    if (!rhs_message_.empty()) why += " (" + rhs_message_ + ")";
    return Fail(Outcome::Diverged, t, rhs_block_, "integration failed: " + why);
  }
  for (int i = 0; i < plan_.n_states; ++i)
    if (!std::isfinite(states_[i]))
      return Fail(Outcome::Diverged, t + plan_.dt, StateOwner(i), "non-finite " + StateName(i));
  return Outcome{};
}

Outcome GraphInstance::Run(StepObserver* observer, InputProvider* external) {
  const double t0 = plan_.t0;
  const int nblocks = static_cast<int>(live_.size());

  // Back to CONFIGURED, tunables in, then init (writes x0).
  for (int i = 0; i < nblocks; ++i) {
    Live& l = live_[i];
    if (running_ && l.api->reset(l.handle) < 0)
      return Fail(Outcome::Failed, t0, i, std::string("reset failed: ") + LastError(l));
    for (auto& m : l.models)
      if (running_ && m->Reset() < 0) return Fail(Outcome::Failed, t0, i, "model '" + m->name() + "' reset failed: " + m->message());
  }
  running_ = true;
  for (auto& tb : tunable_batches_) {
    Live& l = live_[tb.block];
    if (l.api->set_parameters(l.handle, (int32_t)tb.index.size(), tb.index.data(), tb.values.data()) < 0)
      return Fail(Outcome::Failed, t0, tb.block, std::string("set_parameters failed: ") + LastError(l));
  }
  // Models first: a block may predict in its own init.
  for (int i = 0; i < nblocks; ++i)
    for (auto& m : live_[i].models) {
      const cicada_status s = m->Init(t0);
      if (s == CICADA_DISCARD) return Fail(Outcome::Diverged, t0, i, "model '" + m->name() + "' init rejected the parameters: " + m->message());
      if (s < 0) return Fail(Outcome::Failed, t0, i, "model '" + m->name() + "' init failed: " + m->message());
    }
  for (int i = 0; i < nblocks; ++i) {
    Live& l = live_[i];
    const PlannedBlock& b = *l.plan;
    cicada_status s = l.api->init(l.handle, t0, states_.data() + b.x_offset, b.nx);
    if (s == CICADA_DISCARD)  // the component rejects these parameters: a result, not an error
      return Fail(Outcome::Diverged, t0, i, std::string("init rejected the parameters: ") + LastError(l));
    if (s < 0) return Fail(Outcome::Failed, t0, i, std::string("init failed: ") + LastError(l));
  }
  for (int i = 0; i < plan_.n_states; ++i)
    if (!std::isfinite(states_[i])) return Fail(Outcome::Diverged, t0, StateOwner(i), "non-finite initial " + StateName(i));
  if (integrator_) integrator_->Start(t0, states_.data());

  StepObserver::ScalarTracking fused;
  bool every = true;  // every op fires at every major step: no sample-hit bookkeeping
  for (const Op& o : out_ops_) every = every && o.period == 1;
  if (kernel_ && !external) {  // the generated loop, where it applies (it was made for this program)
    if (!observer) return RunKernel(false, fused);
    if (observer->FusedScalarTracking(&fused) && fused.ref == kernel_->ref() && fused.out == kernel_->out())
      return RunKernel(true, fused);
  }
  if (!observer) return every ? Loop<kNoObserver, true>(nullptr, external, fused) : Loop<kNoObserver, false>(nullptr, external, fused);
  if (observer->FusedScalarTracking(&fused))
    return every ? Loop<kFusedObserver, true>(observer, external, fused) : Loop<kFusedObserver, false>(observer, external, fused);
  return every ? Loop<kVirtualObserver, true>(observer, external, fused) : Loop<kVirtualObserver, false>(observer, external, fused);
}

void GraphInstance::UseLoopKernel(std::shared_ptr<const LoopKernel> kernel) {
  if (!kernel) {
    kernel_.reset();
    return;
  }
  StepObserver::ScalarTracking pair;
  pair.ref = kernel->ref();
  pair.out = kernel->out();
  std::vector<void*> handles, functions;
  const LoopKernelSpec mine = GenerateKernel(kernel->ref() >= 0 ? &pair : nullptr, &handles, &functions);
  if (mine.source.empty()) throw RunError("loop kernel: graph '" + plan_.name + "' cannot use one: " + mine.why);
  if (mine.id != kernel->id())
    throw RunError("loop kernel " + kernel->path() + " was generated for another graph than '" + plan_.name + "'");
  kernel_ = std::move(kernel);
  kernel_handles_ = std::move(handles);
  kernel_functions_ = std::move(functions);
}

int32_t GraphInstance::KernelCheck(void* self, long, double t) {
  auto* g = static_cast<GraphInstance*>(self);
  g->kernel_result_ = g->CheckSignals(t);
  return g->kernel_result_.reason != Outcome::Completed;
}

Outcome GraphInstance::RunKernel(bool sums, const StepObserver::ScalarTracking& fused) {
  cicada_loop_kernel_args a{};
  a.signals = signals_.data();
  a.inputs = inputs_.data();
  a.states = states_.data();
  a.handles = kernel_handles_.data();
  a.functions = kernel_functions_.data();
  a.t0 = plan_.t0;
  a.dt = plan_.dt;
  a.steps = plan_.steps;
  if (sums) a.sae = *fused.sae, a.ise = *fused.ise, a.n = *fused.n;
  a.host = this;
  a.check = &GraphInstance::KernelCheck;
  const int rc = kernel_->Run(&a, sums);
  if (sums) *fused.sae = a.sae, *fused.ise = a.ise, *fused.n = a.n;
  // The outcome as Loop reports it: the same t (t0 + k dt, or t0 before the first step).
  if (rc == 1) return kernel_result_;
  if (rc == 2) {
    const double t = a.k < 0 ? plan_.t0 : plan_.t0 + a.k * plan_.dt;
    const Live& l = live_[a.block];
    return Fail(a.status == CICADA_DISCARD ? Outcome::Diverged : Outcome::Failed, t, a.block, LastError(l));
  }
  Outcome done;
  done.t_reached = plan_.t0 + plan_.steps * plan_.dt;
  return done;
}

// The hot loop: the program's ops through plain pointers, failures leave through one cold exit.
// Step k: outputs in evaluation order (ops that fire at k), divergence check, observer, and for
// k < K the updates and the integration to t_{k+1}; the sequence of docs/experiments.md. The
// step is instantiated twice, for k < K and for k = K (no step() calls, nothing after the
// observer), and kEvery drops the sample-hit bookkeeping when every op fires at every step.
template <int kObserver, bool kEvery>
Outcome GraphInstance::Loop(StepObserver* observer, InputProvider* external,
                            const StepObserver::ScalarTracking& fused) {
  const double t0 = plan_.t0, dt = plan_.dt;
  const long steps = plan_.steps;
  const int nblocks = static_cast<int>(live_.size());
  for (Op& o : out_ops_) o.next_hit = 0;
  for (Op& o : upd_ops_) o.next_hit = 0;
  // Advancing blocks: their first output here (it reads no input); later ones come from advance.
  for (const Op& o : adv_ops_) {
    const cicada_status st = o.output(o.handle, t0, o.x, o.nx, o.u, o.nu, o.y, o.ny);
    if (st < 0) {
      const Live& l = live_[o.block];
      return Fail(st == CICADA_DISCARD ? Outcome::Diverged : Outcome::Failed, t0, o.block, LastError(l));
    }
  }
  const double* const sig = signals_.data();
  const int n_finite = n_finite_;
  Op* const out_first = out_ops_.data();
  Op* const out_last = out_first + out_ops_.size();
  Op* const upd_first = upd_ops_.data();
  Op* const upd_last = upd_first + upd_ops_.size();
  Op* const adv_first = adv_ops_.data();
  Op* const adv_last = adv_first + adv_ops_.size();
  const RangeElement* const r_first = range_elements_.data();
  const RangeElement* const r_last = r_first + range_elements_.size();
  const auto restarts = [](const Op& o) { return o.restarts; };
  const bool any_restarts = std::any_of(upd_ops_.begin(), upd_ops_.end(), restarts) ||
                            std::any_of(adv_ops_.begin(), adv_ops_.end(), restarts) ||
                            std::any_of(out_ops_.begin(), out_ops_.end(), restarts);
  const bool adv_restarts = std::any_of(adv_ops_.begin(), adv_ops_.end(), restarts);
  // The fused observer's sums live here during the run and go back on every way out.
  const double* const f_ref = sig + fused.ref;
  const double* const f_out = sig + fused.out;
  double sae = 0, ise = 0;
  long n = 0;
  if (kObserver == kFusedObserver) sae = *fused.sae, ise = *fused.ise, n = *fused.n;

  // The rest twice: for a plain run (every block every step, no integrator, no external inputs)
  // with that code compiled out, and for any other.
  auto run = [&](auto plain_tag) -> Outcome {
    constexpr bool kPlain = kEvery && decltype(plain_tag)::value;
    Integrator* const integrator = kPlain ? nullptr : integrator_.get();
    InputProvider* const ext = kPlain ? nullptr : external;
    const Op* failed = nullptr;
    cicada_status failed_status = CICADA_OK;
    Outcome result;
    double t = t0;
    // The time of the next step: step k's is the one advance was given at step k - 1 (the same
    // expression, t0 + k dt).
    double t_next = t0 + 0L * dt;
    // One major step; false when the run ends here (failed, diverged, integration failed).
    auto step = [&](auto last_tag, long k) __attribute__((always_inline)) -> bool {
      constexpr bool kLast = decltype(last_tag)::value;
      t = t_next;
      // Did a held input change (a discrete block sampled, or the external table moved on)?
      // Then the integrator restarts from here.
      bool hit = ext != nullptr || (kEvery && any_restarts) || adv_restarts;
      if (__builtin_expect(ext != nullptr, 0))
        for (int i = 0; i < nblocks; ++i)
          if (plan_.blocks[i].nu > 0) ext->Inputs(k, t, i, inputs_.data() + u_offset_[i], plan_.blocks[i].nu);
      // Output pass in feedthrough order; discrete outputs are held between hits.
      for (Op* o = out_first; o != out_last; ++o) {
        if (!kEvery) {
          if (o->next_hit != k) continue;
          o->next_hit += o->period;
          hit |= o->restarts;
        }
        for (const Copy* c = o->copy_begin; c != o->copy_end; ++c) *c->dst = *c->src;
        if (!kLast && o->step) {  // with this sample's update
          const cicada_status st = o->step(o->s_handle, t, o->s_u, o->s_nu, o->s_y, o->s_ny);
          if (__builtin_expect(st < 0, 0)) {
            failed = o, failed_status = st;
            return false;
          }
        } else {
          const cicada_status st = o->output(o->handle, t, o->x, o->nx, o->u, o->nu, o->y, o->ny);
          if (__builtin_expect(st < 0, 0)) {
            failed = o, failed_status = st;
            return false;
          }
        }
      }
      // Divergence. A sum of the signals that no finite safe range covers is finite when they all
      // are (an overflow is rescanned); the range test also fails for NaN and infinities.
      bool out_of_range = !AllFinite(sig, n_finite);
      for (const RangeElement* e = r_first; e != r_last; ++e) out_of_range |= !((*e->v >= e->lo) & (*e->v <= e->hi));
      if (__builtin_expect(out_of_range, 0)) {
        result = CheckSignals(t);
        if (result.reason != Outcome::Completed) return false;
      }
      if (kObserver == kFusedObserver) {
        if (k != 0) {
          const double e = *f_ref - *f_out;
          sae += std::fabs(e);
          ise += e * e;
          ++n;
        }
      } else if (kObserver == kVirtualObserver) {
        observer->OnStep(k, t, sig);
      }
      if (kLast) return true;

      // Discrete updates at sample hits, with this step's inputs.
      for (Op* o = upd_first; o != upd_last; ++o) {
        if (!kEvery) {
          if (o->next_hit != k) continue;
          o->next_hit += o->period;
          hit |= o->restarts;
        }
        for (const Copy* c = o->copy_begin; c != o->copy_end; ++c) *c->dst = *c->src;
        const cicada_status st = o->update(o->s_handle, t, o->s_u, o->s_nu);
        if (__builtin_expect(st < 0, 0)) {
          failed = o, failed_status = st;
          return false;
        }
      }
      // Continuous states to t_{k+1}; a hit that changed their held inputs restarts the integrator.
      if (integrator) {
        result = Integrate(k, t, hit);
        if (result.reason != Outcome::Completed) return false;
      }
      // Last, nothing reads this step's signals any more: update + the output at t_{k+1}.
      t_next = t0 + (k + 1) * dt;
      for (Op* o = adv_first; o != adv_last; ++o) {
        for (const Copy* c = o->copy_begin; c != o->copy_end; ++c) *c->dst = *c->src;
        const cicada_status st = o->advance(o->s_handle, t, o->s_u, o->s_nu, t_next, o->s_y, o->s_ny);
        if (__builtin_expect(st < 0, 0)) {
          failed = o, failed_status = st;
          return false;
        }
      }
      return true;
    };
    // In chunks sized by elapsed time, so that a long simulation stops within milliseconds of a
    // signal at no cost per step (StopPoll; the inner loop is the plain loop over k).
    bool ok = true;
    stop_poll_.Start(steps);
    for (long k = 0; k < steps && ok;) {
      const long end = std::min(steps, k + stop_poll_.chunk());
      for (; k < end && ok; ++k) ok = step(std::false_type{}, k);
      if (ok && k < steps) stop_poll_.Check();
    }
    if (ok) step(std::true_type{}, steps);

    if (kObserver == kFusedObserver) *fused.sae = sae, *fused.ise = ise, *fused.n = n;
    if (failed) {
      const Live& l = live_[failed->block];
      return Fail(failed_status == CICADA_DISCARD ? Outcome::Diverged : Outcome::Failed, t, failed->block,
                  LastError(l));
    }
    if (result.reason != Outcome::Completed) return result;
    Outcome done;
    done.t_reached = t0 + steps * dt;
    return done;
  };
  if (kEvery && !external && !integrator_) return run(std::true_type{});
  return run(std::false_type{});
}

}  // namespace cicada::runtime
