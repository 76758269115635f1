// cicada/optimizer.hpp — the C++ base for ask/tell optimizers and its trampolines.
//
//   class Pso : public cicada::Optimizer {
//    public:
//     static constexpr const char* kName = "pso";
//     static void Declare(cicada::Spec<Pso>& s);   // parameters (swarm size, w, c1, c2, ...)
//     void DoInit(const cicada::Problem& p) override;
//     int DoAsk(int max_n, double* x, int64_t* ids) override;
//     void DoTell(int n, const int64_t* ids, const double* f, const int32_t* st) override;
//     bool DoIsDone() override;
//     void DoRecommend(double* x, double* f) override;
//     // Optional, for checkpoint and resume (optimizer.h 1.1): override both.
//     std::string DoSaveState() override;             // throw cicada::Discard while candidates are out
//     void DoLoadState(const std::string& s) override;
//   };
#pragma once

#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "cicada/component.hpp"
#include "cicada/optimizer.h"

namespace cicada {

// The search space in C++ form (a copy of cicada_problem).
struct Problem {
  int dim = 0;
  int n_groups = 1;
  std::vector<double> lower, upper;
  std::vector<int> is_integer, group_id;
  uint64_t seed = 0;
  int64_t max_evaluations = 0;
};

class Optimizer : public Component {
 public:
  static constexpr cicada_kind kKind = CICADA_KIND_OPTIMIZER;
  // Called by configure once every parameter is set: refuse bad settings early.
  virtual void DoConfigure() {}
  virtual void DoInit(const Problem& problem) = 0;
  // Up to max_n candidates into x (row-major) with fresh ids; return how many (0: wait or done).
  virtual int DoAsk(int max_n, double* x, int64_t* ids) = 0;
  virtual void DoTell(int n, const int64_t* ids, const double* f, const int32_t* eval_status) = 0;
  virtual bool DoIsDone() = 0;
  virtual void DoRecommend(double* x, double* f) = 0;
  // Optional JSON report: convergence history, per-swarm data, ...
  virtual std::string DoReport() { return "{}"; }
  virtual void DoReset() {}
  // Optional checkpointing (optimizer.h 1.1). A class that overrides DoSaveState gets the
  // save_state and load_state entries; one that does not has them NULL, and a resumed run starts
  // again. DoSaveState returns the whole run state as bytes (RNG state included, so a resumed run
  // is bit-identical) and throws cicada::Discard while asked candidates are still untold;
  // DoLoadState replaces the run state with bytes DoSaveState produced, or throws.
  virtual std::string DoSaveState() { throw std::logic_error("this optimizer cannot save its state"); }
  virtual void DoLoadState(const std::string&) { throw std::logic_error("this optimizer cannot load a state"); }
};

template <class T>
struct OptimizerTable {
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
  static const char* Describe() {  // NULL when it cannot be made, as a block's
    try {
      static const std::string d = spec().ToJson("optimizer", T::kName).dump();
      return d.c_str();
    } catch (...) {
      return nullptr;
    }
  }
  static Inst* Get(cicada_optimizer o) { return reinterpret_cast<Inst*>(o); }

  static cicada_status Create(const cicada_host_info* host, void* log_ctx, cicada_optimizer* out) {
    if (!out) return CICADA_ERROR;
    *out = nullptr;
    try {
      *out = reinterpret_cast<cicada_optimizer>(new Inst(host, log_ctx));
      return CICADA_OK;
    } catch (...) {
      return CICADA_ERROR;
    }
  }
  static void Destroy(cicada_optimizer o) { delete Get(o); }
  static const char* LastError(cicada_optimizer o) { return o ? Get(o)->error.c_str() : "null handle"; }

  static cicada_status Configure(cicada_optimizer o, const char* params_json) {
    if (!o) return CICADA_ERROR;
    Inst* in = Get(o);
    if (in->state != State::Created) return in->CallOrder("configure");
    cicada_status s = in->Guard([&] {
      detail::Configure(in->obj, spec(), params_json);
      in->obj.T::DoConfigure();
    });
    in->state = s == CICADA_OK ? State::Configured : State::Created;  // a refusal may be retried
    in->configured = s == CICADA_OK;
    return s;
  }

  static cicada_status Init(cicada_optimizer o, const cicada_problem* p) {
    if (!o || !p) return CICADA_ERROR;
    Inst* in = Get(o);
    if (in->state != State::Configured) return in->CallOrder("init");
    cicada_status s = in->Guard([&] {
      if (p->dim < 1) throw std::invalid_argument("the problem has no variables");
      if (!p->lower || !p->upper) throw std::invalid_argument("init: null lower or upper bounds");
      Problem pr;
      pr.dim = p->dim;
      pr.n_groups = p->n_groups < 1 ? 1 : p->n_groups;
      pr.lower.assign(p->lower, p->lower + p->dim);
      pr.upper.assign(p->upper, p->upper + p->dim);
      pr.is_integer.assign(p->dim, 0);
      pr.group_id.assign(p->dim, 0);
      if (p->is_integer) pr.is_integer.assign(p->is_integer, p->is_integer + p->dim);
      if (p->group_id) pr.group_id.assign(p->group_id, p->group_id + p->dim);
      pr.seed = p->seed;
      pr.max_evaluations = p->max_evaluations;
      for (int i = 0; i < pr.dim; ++i)
        if (!(pr.lower[i] <= pr.upper[i]))
          throw std::invalid_argument("variable " + std::to_string(i) + ": lower bound above upper bound");
      in->nx = pr.dim;
      in->obj.T::DoInit(pr);
    });
    if (s == CICADA_OK) in->state = State::Running;
    return s;
  }

  static cicada_status Ask(cicada_optimizer o, int32_t max_n, double* x, int64_t* ids, int32_t* n_out) {
    Inst* in = Get(o);
    if (!in || !n_out) return CICADA_ERROR;
    *n_out = 0;
    if (in->state != State::Running) return in->CallOrder("ask");
    if (max_n < 0 || (max_n > 0 && (!x || !ids))) return in->Fail(CICADA_ERROR, "ask: null buffer or negative max_n");
    return in->Guard([&] { *n_out = in->obj.T::DoAsk(max_n, x, ids); });
  }
  static cicada_status Tell(cicada_optimizer o, int32_t n, const int64_t* ids, const double* f,
                            const int32_t* st) {
    Inst* in = Get(o);
    if (!in) return CICADA_ERROR;
    if (in->state != State::Running) return in->CallOrder("tell");
    if (n < 0 || (n > 0 && (!ids || !f))) return in->Fail(CICADA_ERROR, "tell: null buffer or negative n");
    return in->Guard([&] { in->obj.T::DoTell(n, ids, f, st); });
  }
  static int32_t IsDone(cicada_optimizer o) {
    Inst* in = Get(o);
    if (!in || in->state != State::Running) return 1;
    int32_t done = 1;
    in->Guard([&] { done = in->obj.T::DoIsDone() ? 1 : 0; });
    return done;
  }
  static cicada_status Recommend(cicada_optimizer o, double* x, double* f) {
    Inst* in = Get(o);
    if (!in) return CICADA_ERROR;
    if (in->state != State::Running) return in->CallOrder("recommend");
    if (!x || !f) return in->Fail(CICADA_ERROR, "recommend: null buffer");
    return in->Guard([&] { in->obj.T::DoRecommend(x, f); });
  }
  static const char* Report(cicada_optimizer o) {
    Inst* in = Get(o);
    if (!in || in->state != State::Running) return "{}";
    cicada_status s = in->Guard([&] { in->report = in->obj.T::DoReport(); });
    return s == CICADA_OK ? in->report.c_str() : "{}";
  }
  static cicada_status Reset(cicada_optimizer o) {
    Inst* in = Get(o);
    if (!in) return CICADA_ERROR;
    if (in->state == State::Created) return in->CallOrder("reset");
    if (in->ResetToCreated()) return CICADA_OK;
    cicada_status s = in->Guard([&] { in->obj.T::DoReset(); });
    if (s == CICADA_OK) {  // as for blocks: a successful reset also clears last_error
      in->state = State::Configured;
      in->error.clear();
    }
    return s;
  }

  static cicada_status SaveState(cicada_optimizer o, uint8_t* buf, int64_t cap, int64_t* len) {
    Inst* in = Get(o);
    if (!in || !len) return CICADA_ERROR;
    *len = 0;
    if (in->state != State::Running) return in->CallOrder("save_state");
    if (cap < 0 || (cap > 0 && !buf)) return in->Fail(CICADA_ERROR, "save_state: null buffer or negative capacity");
    std::string bytes;
    cicada_status s = in->Guard([&] { bytes = in->obj.T::DoSaveState(); });
    if (s != CICADA_OK) return s;
    *len = static_cast<int64_t>(bytes.size());
    if (cap == 0 && !buf) return CICADA_OK;  // a size query
    if (*len > cap) return CICADA_DISCARD;
    std::memcpy(buf, bytes.data(), bytes.size());
    return CICADA_OK;
  }
  static cicada_status LoadState(cicada_optimizer o, const uint8_t* buf, int64_t len) {
    Inst* in = Get(o);
    if (!in) return CICADA_ERROR;
    if (in->state != State::Running) return in->CallOrder("load_state");
    if (len < 0 || (len > 0 && !buf)) return in->Fail(CICADA_ERROR, "load_state: null buffer or negative length");
    const std::string bytes(reinterpret_cast<const char*>(buf), static_cast<size_t>(len));
    return in->Guard([&] { in->obj.T::DoLoadState(bytes); });
  }
  // Overridden when &T::DoSaveState is no longer the base class's member.
  static constexpr bool kSavesState =
      !std::is_same_v<decltype(&T::DoSaveState), std::string (Optimizer::*)()>;

  static const cicada_optimizer_api* Api() {
    static const cicada_optimizer_api api = {
        sizeof(cicada_optimizer_api), CICADA_ABI_VERSION, T::kName, CICADA_KIND_OPTIMIZER, 0,
        &Describe, &Create, &Destroy, &LastError, &Configure, &Init, &Ask, &Tell, &IsDone,
        &Recommend, &Report, &Reset,
        kSavesState ? &SaveState : nullptr, kSavesState ? &LoadState : nullptr};
    return &api;
  }
};

}  // namespace cicada
