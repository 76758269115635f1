// cicada/block.hpp — the C++ base for plants, models, controllers, trajectories and objectives,
// and the trampolines that turn a class into a cicada_block_api table.
//
// A block class is plain physics. The SDK checks handles, call order and buffer lengths, catches
// exceptions, and sets parameters; the class implements only the Do* methods it needs:
//
//   class Narx : public cicada::Plant {
//    public:
//     static constexpr const char* kName = "narx";
//     static void Declare(cicada::Spec<Narx>& s);                 // ports, parameters, timing
//     void DoInit(double t0, double* x0) override;                // derived data, initial state
//     void DoOutput(double t, const double* x, const double* u, double* y) override;
//     void DoUpdate(double t, const double* u) override;          // discrete blocks
//     void DoDerivatives(double t, const double* x, const double* u, double* xdot) override;
//   };
#pragma once

#include <cmath>
#include <new>
#include <type_traits>
#include <vector>

#include "cicada/block.h"
#include "cicada/component.hpp"
#include "cicada/model_handle.hpp"

namespace cicada {

class Block : public Component {
 public:
  // Called by configure once every parameter is set: check combinations of fixed parameters and
  // refuse early (throw std::invalid_argument with a message naming them).
  virtual void DoConfigure() {}
  // Called by init: every parameter is set. Compute derived quantities and write the initial
  // continuous state (StateCount() values) into x0. Throw cicada::Discard when the parameters
  // are infeasible together (the run counts as diverged); any other exception is an error.
  virtual void DoInit(double t0, double* x0) { (void)t0; (void)x0; }
  // y = g(t, x, u). Must not change the object: it may be called many times per step.
  virtual void DoOutput(double t, const double* x, const double* u, double* y) = 0;
  // Continuous blocks: xdot = f(t, x, u). Throw cicada::Discard outside the model's domain.
  virtual void DoDerivatives(double t, const double* x, const double* u, double* xdot) {
    (void)t; (void)x; (void)u; (void)xdot;
  }
  // Discrete blocks, at each sample hit after DoOutput: advance the discrete state.
  virtual void DoUpdate(double t, const double* u) { (void)t; (void)u; }
  // Optional, discrete blocks whose inputs are all feedthrough: DoOutput then DoUpdate in one
  // pass, for a block whose update would otherwise recompute what its output just computed (a
  // controller law). Declare it in the class (not virtual) to use it; it must write the same y
  // and leave the same state as the pair, which the host still calls where step does not apply.
  void DoStep(double t, const double* u, double* y) { (void)t; (void)u; (void)y; }
  // Forget the run (discrete state, histories); parameters stay. DoInit follows before reuse.
  virtual void DoReset() {}
  // Optional, after configure: groups of tunable elements that depend on the configuration, as
  // JSON {"param": ["group of element 0", ...]}; "" keeps the descriptor's group for all.
  virtual std::string DoTunableGroups() const { return ""; }
  // Optional, continuous blocks, after configure: the sparsity pattern of d(xdot)/dx in
  // compressed columns (col_ptr: StateCount() + 1 offsets; rows: the rows of column j at
  // rows[col_ptr[j] .. col_ptr[j+1])). It must hold for every state, input and tunable value.
  // Return false (the default) for none: the host then uses a dense Jacobian.
  virtual bool DoJacobianPattern(std::vector<int32_t>& col_ptr, std::vector<int32_t>& rows) const {
    (void)col_ptr; (void)rows;
    return false;
  }

  // Optional, continuous blocks with events (ABI 1.6, block.h): declare these in the class itself
  // (not virtual, like DoStep); a class that declares none of them has no events. The number of
  // event indicators (fixed after configure); the indicators z at (t, x, u), without changing the
  // object (a state event is a sign change of one); at an event (kind: CICADA_EVENT_STATE / TIME /
  // STEP or-ed; roots[i] = +1 / -1 where indicator i rose / fell through 0) update the discrete
  // state, and return true after overwriting x with a reinitialised state; the next time event
  // (+infinity: none), asked after DoInit and after every DoEvent; after each completed integrator
  // step, true to ask for a step event there.
  int DoEventIndicatorCount() const { return 0; }
  void DoEventIndicators(double t, const double* x, const double* u, double* z) const {
    (void)t; (void)x; (void)u; (void)z;
  }
  bool DoEvent(double t, double* x, const double* u, int kind, const int32_t* roots) {
    (void)t; (void)x; (void)u; (void)kind; (void)roots;
    return false;
  }
  double DoTimeEvent() const { return HUGE_VAL; }
  bool DoCompletedStep(double t, const double* x, const double* u) {
    (void)t; (void)x; (void)u;
    return false;
  }

  // Blocks with model slots (Spec::ModelSlot, ABI 1.4): called once the host has bound every
  // slot, before DoInit. Look the handles up here (BoundModel) or check what the models offer
  // (CanLearn, HasJacobian) and throw std::invalid_argument to refuse.
  virtual void DoBindModels() {}
  // The model bound to a slot; throws std::logic_error for a name not declared, or before binding.
  ModelHandle& BoundModel(const std::string& slot) {
    for (auto& m : models_)
      if (m.Slot() == slot) return m;
    throw std::logic_error("no model slot '" + slot + "' is bound");
  }
  ModelHandle& BoundModel(int i) { return models_.at(static_cast<size_t>(i)); }
  int BoundModelCount() const { return static_cast<int>(models_.size()); }

  int StateCount() const { return nx_; }
  int InputCount() const { return nu_; }
  int OutputCount() const { return ny_; }

 private:
  template <class T> friend struct BlockTable;
  int nx_ = 0, nu_ = 0, ny_ = 0;
  std::vector<ModelHandle> models_;  // one per declared slot, in declaration order, once bound
  std::vector<int32_t> pattern_cols_, pattern_rows_;  // the last DoJacobianPattern, for the C table
};

// Kind bases: derive from the one that says what the block is.
struct Plant : Block { static constexpr cicada_kind kKind = CICADA_KIND_PLANT; };
// A model block may also be a model service (ABI 1.4, cicada/model.h): declare these in the class
// itself (not virtual, like DoStep). DoModelSizes and DoPredict make it one; DoJacobian (values
// and dy/dx, row-major Outputs x Inputs per point) and DoLearn are optional (without DoJacobian
// callers difference predict; without DoLearn it is an offline model). Points are row-major
// batches of n. Predict and Jacobian must not change the model; none of them should allocate.
struct Model : Block {
  static constexpr cicada_kind kKind = CICADA_KIND_MODEL;
  void DoModelSizes(int& n_inputs, int& n_outputs) const { n_inputs = n_outputs = 0; }
  void DoPredict(int n, const double* x, double* y) const { (void)n; (void)x; (void)y; }
  void DoJacobian(int n, const double* x, double* y, double* dydx) const { (void)n; (void)x; (void)y; (void)dydx; }
  void DoLearn(int n, const double* x, const double* y) { (void)n; (void)x; (void)y; }
  // The number of centres now, or -1 for a model without such a size.
  int DoModelSize() const { return -1; }
};
struct Controller : Block { static constexpr cicada_kind kKind = CICADA_KIND_CONTROLLER; };
struct Trajectory : Block { static constexpr cicada_kind kKind = CICADA_KIND_TRAJECTORY; };
struct Objective : Block { static constexpr cicada_kind kKind = CICADA_KIND_OBJECTIVE; };

inline const char* KindName(cicada_kind k) {
  switch (k) {
    case CICADA_KIND_PLANT: return "plant";
    case CICADA_KIND_MODEL: return "model";
    case CICADA_KIND_CONTROLLER: return "controller";
    case CICADA_KIND_TRAJECTORY: return "trajectory";
    case CICADA_KIND_OBJECTIVE: return "objective";
    case CICADA_KIND_OPTIMIZER: return "optimizer";
    default: return "user";
  }
}

// The static pieces of one block class: its spec (built once), descriptor and C table.
template <class T>
struct BlockTable {
  using Inst = Instance<T>;
  using State = detail::State;

  static const Spec<T>& spec() {
    static const Spec<T> s = [] {
      Spec<T> sp;
      T::Declare(sp);
      return sp;
    }();
    return s;
  }
  // NULL when the descriptor cannot be made (Declare() or the JSON dump threw): the host then
  // skips the library naming the component, instead of an exception crossing the C boundary.
  static const char* Describe() {
    try {
      static const std::string d = [] {
        nlohmann::json j = spec().ToJson(KindName(T::kKind), T::kName);
        if constexpr (kService) j["model_service"] = {{"jacobian", kOwnJacobian}, {"learn", kOwnLearn}};
        return j.dump();
      }();
      return d.c_str();
    } catch (...) {
      return nullptr;
    }
  }
  static Inst* Get(cicada_block b) { return reinterpret_cast<Inst*>(b); }
  // Does the class define its own DoStep? (If not, the name finds Block's.)
  static constexpr bool kOwnStep =
      !std::is_same_v<decltype(&T::DoStep), void (Block::*)(double, const double*, double*)>;
  // Events (ABI 1.6): does the class declare its own indicators, time events or completed-step hook?
  static constexpr bool kOwnEvents =
      !std::is_same_v<decltype(&T::DoEventIndicatorCount), int (Block::*)() const> ||
      !std::is_same_v<decltype(&T::DoTimeEvent), double (Block::*)() const>;
  static constexpr bool kOwnCompletedStep =
      !std::is_same_v<decltype(&T::DoCompletedStep), bool (Block::*)(double, const double*, const double*)>;
  // Model services (ABI 1.4): which of Model's hooks the class declares itself.
  static constexpr bool kIsModel = std::is_base_of_v<Model, T>;
  template <class U, bool = std::is_base_of_v<Model, U>>
  struct Own {
    static constexpr bool predict = false, jacobian = false, learn = false, size = false;
  };
  template <class U>
  struct Own<U, true> {
    static constexpr bool predict =
        !std::is_same_v<decltype(&U::DoPredict), void (Model::*)(int, const double*, double*) const>;
    static constexpr bool jacobian =
        !std::is_same_v<decltype(&U::DoJacobian), void (Model::*)(int, const double*, double*, double*) const>;
    static constexpr bool learn = !std::is_same_v<decltype(&U::DoLearn), void (Model::*)(int, const double*, const double*)>;
    static constexpr bool size = !std::is_same_v<decltype(&U::DoModelSize), int (Model::*)() const>;
  };
  static constexpr bool kService = Own<T>::predict;
  static constexpr bool kOwnJacobian = kService && Own<T>::jacobian;
  static constexpr bool kOwnLearn = kService && Own<T>::learn;

  static cicada_status Create(const cicada_host_info* host, void* log_ctx, cicada_block* out) {
    if (!out) return CICADA_ERROR;
    *out = nullptr;
    try {
      *out = reinterpret_cast<cicada_block>(new Inst(host, log_ctx));
      return CICADA_OK;
    } catch (...) {
      return CICADA_ERROR;
    }
  }
  static void Destroy(cicada_block b) { delete Get(b); }
  static const char* LastError(cicada_block b) { return b ? Get(b)->error.c_str() : "null handle"; }

  static cicada_status Configure(cicada_block b, const char* params_json) {
    if (!b) return CICADA_ERROR;
    Inst* in = Get(b);
    if (in->state != State::Created) return in->CallOrder("configure");
    cicada_status s = in->Guard([&] {
      detail::Configure(in->obj, spec(), params_json);
      in->obj.T::DoConfigure();
      Block& blk = in->obj;
      blk.nx_ = detail::ResolveSize(in->obj, spec(), spec().states());
      blk.nu_ = 0;
      for (auto& p : spec().inputs()) blk.nu_ += detail::ResolveSize(in->obj, spec(), p.size);
      blk.ny_ = 0;
      for (auto& p : spec().outputs()) blk.ny_ += detail::ResolveSize(in->obj, spec(), p.size);
      in->nx = blk.nx_; in->nu = blk.nu_; in->ny = blk.ny_;
      in->slots = detail::ParameterSlots(in->obj, spec());
      if constexpr (kService) in->obj.T::DoModelSizes(in->model_in, in->model_out);
      blk.models_.clear();  // a new configuration binds anew
    });
    if (s == CICADA_OK) {
      in->state = State::Configured;
      in->configured = true;
    } else {
      in->state = State::Created;  // a refused configuration may be retried
    }
    return s;
  }

  static cicada_status SetParameters(cicada_block b, int32_t n, const int32_t* index,
                                     const double* value) {
    if (!b) return CICADA_ERROR;
    Inst* in = Get(b);
    if (in->state != State::Configured) return in->CallOrder("set_parameters");
    return in->Guard([&] {
      const auto& ps = spec().parameters();
      for (int32_t i = 0; i < n; ++i) {
        if (index[i] < 0 || index[i] >= static_cast<int32_t>(in->slots.size()))
          throw std::invalid_argument("parameter slot " + std::to_string(index[i]) + " out of range");
        const auto [param, element] = in->slots[index[i]];
        const auto& p = ps[param];
        if (p.mutability != Mutability::Tunable)  // fixed: once, by configure; online: never
          throw std::invalid_argument("parameter '" + p.name + "' is " + ToString(p.mutability) +
                                      ", not tunable: only configure sets it");
        if (p.is_vector) (in->obj.*(p.real_vector))[element] = value[i];
        else detail::ApplyNumber(in->obj, p, value[i]);
      }
    });
  }

  static cicada_status Init(cicada_block b, double t0, double* x0, int32_t nx) {
    if (!b) return CICADA_ERROR;
    Inst* in = Get(b);
    if (in->state != State::Configured) return in->CallOrder("init");
    if (nx != in->nx) return in->Fail(CICADA_ERROR, "init: state length " + std::to_string(nx) +
                                                         ", expected " + std::to_string(in->nx));
    if (!spec().model_slots().empty() && in->obj.models_.empty())
      return in->Fail(CICADA_ERROR, "init: model slot '" + spec().model_slots().front().name +
                                        "' is not bound (bind_models must come first)");
    cicada_status s = in->Guard([&] { in->obj.T::DoInit(t0, x0); });
    if (s == CICADA_OK) in->state = State::Running;
    return s;
  }

  static cicada_status Output(cicada_block b, double t, const double* x, int32_t nx,
                              const double* u, int32_t nu, double* y, int32_t ny) {
    Inst* in = Get(b);
    if (!in || in->state != State::Running) return in ? in->CallOrder("output") : CICADA_ERROR;
    if (nx != in->nx || nu != in->nu || ny != in->ny) return LengthError(in, "output");
    return in->Guard([&] { in->obj.T::DoOutput(t, x, u, y); });
  }

  static cicada_status Derivatives(cicada_block b, double t, const double* x, int32_t nx,
                                   const double* u, int32_t nu, double* xdot) {
    Inst* in = Get(b);
    if (!in || in->state != State::Running) return in ? in->CallOrder("derivatives") : CICADA_ERROR;
    if (nx != in->nx || nu != in->nu) return LengthError(in, "derivatives");
    return in->Guard([&] { in->obj.T::DoDerivatives(t, x, u, xdot); });
  }

  static cicada_status Update(cicada_block b, double t, const double* u, int32_t nu) {
    Inst* in = Get(b);
    if (!in || in->state != State::Running) return in ? in->CallOrder("update") : CICADA_ERROR;
    if (nu != in->nu) return LengthError(in, "update");
    return in->Guard([&] { in->obj.T::DoUpdate(t, u); });
  }

  static cicada_status Step(cicada_block b, double t, const double* u, int32_t nu, double* y, int32_t ny) {
    Inst* in = Get(b);
    if (!in || in->state != State::Running) return in ? in->CallOrder("step") : CICADA_ERROR;
    if (nu != in->nu || ny != in->ny) return LengthError(in, "step");
    return in->Guard([&] {
      if constexpr (kOwnStep) {
        in->obj.T::DoStep(t, u, y);
      } else {
        in->obj.T::DoOutput(t, nullptr, u, y);
        in->obj.T::DoUpdate(t, u);
      }
    });
  }

  static cicada_status Advance(cicada_block b, double t, const double* u, int32_t nu, double t_next, double* y,
                               int32_t ny) {
    Inst* in = Get(b);
    if (!in || in->state != State::Running) return in ? in->CallOrder("advance") : CICADA_ERROR;
    if (nu != in->nu || ny != in->ny) return LengthError(in, "advance");
    return in->Guard([&] {
      in->obj.T::DoUpdate(t, u);
      in->obj.T::DoOutput(t_next, nullptr, u, y);
    });
  }

  static const char* TunableGroups(cicada_block b) {
    Inst* in = Get(b);
    if (!in || in->state == State::Created || in->state == State::Failed) return nullptr;
    cicada_status s = in->Guard([&] { in->groups = in->obj.T::DoTunableGroups(); });
    return s == CICADA_OK && !in->groups.empty() ? in->groups.c_str() : nullptr;
  }

  static cicada_status JacobianPattern(cicada_block b, int32_t nx, const int32_t** col_ptr,
                                       const int32_t** row_idx) {
    Inst* in = Get(b);
    if (!in || !col_ptr || !row_idx) return CICADA_ERROR;
    *col_ptr = *row_idx = nullptr;
    if (in->state != State::Configured && in->state != State::Running) return in->CallOrder("jacobian_pattern");
    if (nx != in->nx) return LengthError(in, "jacobian_pattern");
    Block& blk = in->obj;
    bool has = false;
    cicada_status s = in->Guard([&] {
      blk.pattern_cols_.clear(), blk.pattern_rows_.clear();
      has = in->obj.T::DoJacobianPattern(blk.pattern_cols_, blk.pattern_rows_);
    });
    if (s == CICADA_OK && has) *col_ptr = blk.pattern_cols_.data(), *row_idx = blk.pattern_rows_.data();
    return s;
  }

  static cicada_status Reset(cicada_block b) {
    if (!b) return CICADA_ERROR;
    Inst* in = Get(b);
    if (in->state == State::Created) return in->CallOrder("reset");
    if (in->ResetToCreated()) return CICADA_OK;
    cicada_status s = in->Guard([&] { in->obj.T::DoReset(); });
    if (s == CICADA_OK) {
      in->state = State::Configured;
      in->error.clear();
    }
    return s;
  }

  // ---- 1.4: model services ----
  static cicada_status ModelSizes(cicada_block b, int32_t* n_inputs, int32_t* n_outputs) {
    Inst* in = Get(b);
    if (!in || !n_inputs || !n_outputs) return CICADA_ERROR;
    if (in->state != State::Configured && in->state != State::Running) return in->CallOrder("model_sizes");
    *n_inputs = in->model_in, *n_outputs = in->model_out;
    return CICADA_OK;
  }
  static cicada_status PointLengths(Inst* in, const char* call, int32_t n, int32_t n_x, int32_t n_y) {
    if (in->state != State::Running) return in->CallOrder(call);
    if (n < 0 || static_cast<int64_t>(n) * in->model_in != n_x || static_cast<int64_t>(n) * in->model_out != n_y)
      return in->Fail(CICADA_ERROR, std::string(call) + ": " + std::to_string(n) + " points need " +
                                        std::to_string(int64_t{n} * in->model_in) + " inputs and " +
                                        std::to_string(int64_t{n} * in->model_out) + " outputs, got " +
                                        std::to_string(n_x) + " and " + std::to_string(n_y));
    return CICADA_OK;
  }
  static cicada_status Predict(cicada_block b, int32_t n, const double* x, int32_t n_x, double* y, int32_t n_y) {
    Inst* in = Get(b);
    if (!in) return CICADA_ERROR;
    if (cicada_status s = PointLengths(in, "predict", n, n_x, n_y); s != CICADA_OK) return s;
    return in->Guard([&] { if constexpr (kIsModel) in->obj.T::DoPredict(n, x, y); });
  }
  static cicada_status Jacobian(cicada_block b, int32_t n, const double* x, int32_t n_x, double* y, int32_t n_y,
                                double* dydx, int32_t n_j) {
    Inst* in = Get(b);
    if (!in) return CICADA_ERROR;
    if (cicada_status s = PointLengths(in, "jacobian", n, n_x, n_y); s != CICADA_OK) return s;
    if (static_cast<int64_t>(n_y) * in->model_in != n_j)
      return in->Fail(CICADA_ERROR, "jacobian: dydx needs " + std::to_string(int64_t{n_y} * in->model_in) +
                                        " values, got " + std::to_string(n_j));
    return in->Guard([&] { if constexpr (kIsModel) in->obj.T::DoJacobian(n, x, y, dydx); });
  }
  static cicada_status Learn(cicada_block b, int32_t n, const double* x, int32_t n_x, const double* y, int32_t n_y) {
    Inst* in = Get(b);
    if (!in) return CICADA_ERROR;
    if (cicada_status s = PointLengths(in, "learn", n, n_x, n_y); s != CICADA_OK) return s;
    return in->Guard([&] { if constexpr (kIsModel) in->obj.T::DoLearn(n, x, y); });
  }
  static int32_t ModelSize(cicada_block b) {
    Inst* in = Get(b);
    if (!in || in->state != State::Running) return -1;
    int32_t n = -1;
    in->Guard([&] { if constexpr (kIsModel) n = in->obj.T::DoModelSize(); });
    return n;
  }
  // One ref per declared slot, in any order, each of the declared sizes.
  static cicada_status BindModels(cicada_block b, int32_t n, const cicada_model_ref* refs) {
    Inst* in = Get(b);
    if (!in) return CICADA_ERROR;
    if (in->state != State::Configured) return in->CallOrder("bind_models");
    const auto& decl = spec().model_slots();
    return in->Guard([&] {
      if (n != static_cast<int32_t>(decl.size()) || (n > 0 && !refs))
        throw std::invalid_argument("bind_models: " + std::to_string(n) + " models for " +
                                    std::to_string(decl.size()) + " declared slots");
      std::vector<ModelHandle> bound;
      for (auto& d : decl) {
        const cicada_model_ref* r = nullptr;
        for (int32_t i = 0; i < n; ++i)
          if (refs[i].slot && d.name == refs[i].slot) r = &refs[i];
        if (!r || !r->api) throw std::invalid_argument("bind_models: no model for slot '" + d.name + "'");
        const int ni = detail::ResolveSize(in->obj, spec(), d.inputs);
        const int no = detail::ResolveSize(in->obj, spec(), d.outputs);
        if (r->n_inputs != ni || r->n_outputs != no)
          throw std::invalid_argument("model slot '" + d.name + "' takes " + std::to_string(ni) + " input(s) and " +
                                      std::to_string(no) + " output(s); the model has " + std::to_string(r->n_inputs) +
                                      " and " + std::to_string(r->n_outputs));
        bound.emplace_back(*r);
      }
      Block& blk = in->obj;
      blk.models_ = std::move(bound);
      try {
        in->obj.T::DoBindModels();
      } catch (...) {
        blk.models_.clear();
        throw;
      }
    });
  }

  static cicada_status EventSizes(cicada_block b, int32_t* n_indicators, int32_t* uses) {
    Inst* in = Get(b);
    if (!in || !n_indicators || !uses) return CICADA_ERROR;
    *n_indicators = *uses = 0;
    if (in->state != State::Configured && in->state != State::Running) return in->CallOrder("event_sizes");
    return in->Guard([&] {
      *n_indicators = static_cast<int32_t>(in->obj.T::DoEventIndicatorCount());
      *uses = (kOwnEvents ? CICADA_EVENT_TIME : 0) | (kOwnCompletedStep ? CICADA_EVENT_STEP : 0);
    });
  }

  static cicada_status EventIndicators(cicada_block b, double t, const double* x, int32_t nx, const double* u,
                                       int32_t nu, double* z, int32_t nz) {
    Inst* in = Get(b);
    if (!in || in->state != State::Running) return in ? in->CallOrder("event_indicators") : CICADA_ERROR;
    if (nx != in->nx || nu != in->nu || nz != in->obj.T::DoEventIndicatorCount()) return LengthError(in, "event_indicators");
    return in->Guard([&] { in->obj.T::DoEventIndicators(t, x, u, z); });
  }

  static cicada_status Event(cicada_block b, double t, double* x, int32_t nx, const double* u, int32_t nu,
                             int32_t kind, const int32_t* roots, int32_t nz, int32_t* states_changed) {
    Inst* in = Get(b);
    if (!in || !states_changed) return CICADA_ERROR;
    if (in->state != State::Running) return in->CallOrder("event");
    if (nx != in->nx || nu != in->nu || nz != in->obj.T::DoEventIndicatorCount()) return LengthError(in, "event");
    *states_changed = 0;
    return in->Guard([&] { *states_changed = in->obj.T::DoEvent(t, x, u, kind, roots) ? 1 : 0; });
  }

  static cicada_status TimeEvent(cicada_block b, double* t_next) {
    Inst* in = Get(b);
    if (!in || !t_next) return CICADA_ERROR;
    if (in->state != State::Running) return in->CallOrder("time_event");
    return in->Guard([&] { *t_next = in->obj.T::DoTimeEvent(); });
  }

  static cicada_status CompletedStep(cicada_block b, double t, const double* x, int32_t nx, const double* u,
                                     int32_t nu, int32_t* enter_event) {
    Inst* in = Get(b);
    if (!in || !enter_event) return CICADA_ERROR;
    if (in->state != State::Running) return in->CallOrder("completed_step");
    if (nx != in->nx || nu != in->nu) return LengthError(in, "completed_step");
    *enter_event = 0;
    return in->Guard([&] { *enter_event = in->obj.T::DoCompletedStep(t, x, u) ? 1 : 0; });
  }

  static cicada_status LengthError(Inst* in, const char* call) {
    return in->Fail(CICADA_ERROR, std::string(call) + ": buffer lengths differ from the configured sizes (nx=" +
                                      std::to_string(in->nx) + ", nu=" + std::to_string(in->nu) +
                                      ", ny=" + std::to_string(in->ny) + ")");
  }

  static const cicada_block_api* Api() {
    static const cicada_block_api api = {
        sizeof(cicada_block_api), CICADA_ABI_VERSION, T::kName, T::kKind, 0,
        &Describe, &Create, &Destroy, &LastError, &Configure, &SetParameters, &Init,
        &Output, &Derivatives, &Update, &Reset, &Step, &TunableGroups, &Advance,
        &JacobianPattern,
        kService ? &ModelSizes : nullptr, kService ? &Predict : nullptr,
        kOwnJacobian ? &Jacobian : nullptr, kOwnLearn ? &Learn : nullptr,
        kService ? &ModelSize : nullptr,
        spec().model_slots().empty() ? nullptr : &BindModels,
        nullptr,  // configured_descriptor: an SDK class's shape is its static descriptor
        kOwnEvents || kOwnCompletedStep ? &EventSizes : nullptr, kOwnEvents ? &EventIndicators : nullptr,
        kOwnEvents || kOwnCompletedStep ? &Event : nullptr, &TimeEvent, &CompletedStep};
    return &api;
  }
};

}  // namespace cicada
