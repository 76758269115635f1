// One live copy of a Plan: its block instances, signal and state buffers, and the closed-loop
// simulator. A worker thread owns one GraphInstance; many run side by side.
//
// Timing: major steps t_k = t0 + k dt, k = 0..steps. At each major step the blocks are evaluated
// in feedthrough order (continuous blocks always; discrete blocks at their sample hits, their
// outputs held in between), observers see the signals, discrete blocks update, and the
// continuous state is integrated to t_{k+1} with the discrete outputs held (zero-order hold).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "cicada/runtime/integrator.hpp"
#include "cicada/runtime/interrupt.hpp"
#include "cicada/runtime/loop_kernel.hpp"
#include "cicada/runtime/plan.hpp"

namespace cicada::runtime {

// How a simulation ended. Diverged runs are results (penalised, counted); failed ones are errors.
struct Outcome {
  enum Reason { Completed, Diverged, Failed };
  Reason reason = Completed;
  double t_reached = 0;
  std::string component;  // who diverged or failed, if known
  std::string message;
  static const char* Name(Reason r) {
    return r == Completed ? "completed" : r == Diverged ? "diverged" : "failed";
  }
};

// Sees the signal vector after the output pass of each major step.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void OnStep(long k, double t, const double* signals) = 0;

  // Optional fast path. An observer whose OnStep only does, for k >= 1,
  //   e = signals[ref] - signals[out]; *sae += |e|; *ise += e * e; ++*n;
  // may describe that here and return true. The runtime then does exactly this arithmetic (same
  // operations, same order) inside its loop instead of calling OnStep, and leaves the sums in
  // the observer's members whenever Run returns. Used only when it is the run's one observer.
  struct ScalarTracking {
    int ref = 0, out = 0;
    double* sae = nullptr;
    double* ise = nullptr;
    long* n = nullptr;
  };
  virtual bool FusedScalarTracking(ScalarTracking* /*fused*/) { return false; }
};

// Feeds inputs that no connection drives (simulate-plant), once per major step.
class InputProvider {
 public:
  virtual ~InputProvider() = default;
  // u: the block's whole input buffer (every port concatenated).
  virtual void Inputs(long k, double t, int block, double* u, int nu) = 0;
};

class GraphInstance {
 public:
  explicit GraphInstance(const Plan& plan);  // creates and configures every block; throws RunError
  ~GraphInstance();
  GraphInstance(const GraphInstance&) = delete;
  GraphInstance& operator=(const GraphInstance&) = delete;

  // Sets the plan's tunables (values in Plan::tunables order) for the next Run.
  void SetTunables(const double* values);
  // Runs one closed-loop simulation from t0; the instance is reusable afterwards.
  Outcome Run(StepObserver* observer = nullptr, InputProvider* inputs = nullptr);

  const Plan& plan() const { return plan_; }
  // Every signal (Plan::signals offsets) as the last Run left it: the values at its last major step.
  const std::vector<double>& signals() const { return signals_; }
  long rhs_evaluations() const { return rhs_evals_; }
  // The linear solver CVODE uses: "dense" or "sparse" (KLU); "" for the other integrators.
  const std::string& linear_solver() const { return linear_solver_; }
  // The integrator's counters of the last run (CVODE's steps, Jacobians, failures ...).
  IntegratorStatistics integrator_statistics() const { return integrator_ ? integrator_->statistics() : IntegratorStatistics{}; }

  // The major-step loop of this instance's program generated as C++ (loop_kernel.hpp,
  // docs/loop-kernels.md). fused: the tracking pair to accumulate, or null for a kernel that
  // serves runs without an observer only. The spec's source is empty (and why says why) when the
  // program is outside what kernels cover.
  LoopKernelSpec LoopKernelFor(const StepObserver::ScalarTracking* fused = nullptr) const;
  // From now on, Run uses the kernel instead of the generic loop whenever it applies (no external
  // inputs; no observer, or a lone observer fusing the kernel's pair). Throws RunError when the
  // kernel was generated for another program. Null goes back to the generic loop.
  void UseLoopKernel(std::shared_ptr<const LoopKernel> kernel);

 private:
  struct Live;
  static int RhsThunk(void* ctx, double t, const double* x, double* xdot);
  int Rhs(double t, const double* x, double* xdot);
  void ChooseLinearSolver(IntegratorOptions& o);
  void CreateBlocks();         // create + configure each block; all or none
  void BatchTunables();        // tunable_batches_, one per block
  void CollectSafeRanges();    // range_elements_ and n_finite_
  void BindModels(int block);  // the block's model slots (ABI 1.4)
  void Gather(int block);
  [[gnu::cold, gnu::noinline]] Outcome Fail(Outcome::Reason r, double t, int block, const std::string& what);
  [[gnu::cold, gnu::noinline]] Outcome CheckSignals(double t);  // names what diverged, if anything
  Outcome CheckBlock(int block, double t);  // the block's outputs: finite, within their safe ranges
  [[gnu::cold, gnu::noinline]] int BlameDerivative(const double* xdot);  // names the block, returns 1
  std::string ElementName(int block, int signal) const;  // "p.y", or "p.y[2]" in a vector port
  int StateOwner(int state) const;                        // the block whose state it is, or -1
  std::string StateName(int state) const;                 // "state 2 of 3" (of its block)
  Outcome Integrate(long k, double t, bool restart);
  // Events (ABI 1.6, graph_events.cpp): the blocks that have them, as the integrator's EventHooks
  // (o.events stays null, and nothing changes, when none has).
  friend struct GraphEvents;
  void CollectEvents(IntegratorOptions& o);
  struct EventBlock {
    int block, nz, z_offset;  // its indicators at z[z_offset .. z_offset + nz)
    bool step_hook;           // it wants completed_step
    bool time_events;         // it may ask for time events
  };
  std::vector<EventBlock> event_blocks_;
  EventHooks event_hooks_;
  // The major-step loop, one instantiation per observer kind (none, fused, virtual).
  template <int kObserver, bool kEvery>
  Outcome Loop(StepObserver* observer, InputProvider* external, const StepObserver::ScalarTracking& fused);
  // The same run through kernel_ (sums: with the fused pair).
  Outcome RunKernel(bool sums, const StepObserver::ScalarTracking& fused);
  static int32_t KernelCheck(void* self, long k, double t);
  LoopKernelSpec GenerateKernel(const StepObserver::ScalarTracking* fused, std::vector<void*>* handles,
                                std::vector<void*>* functions) const;

  const Plan& plan_;
  StopPoll stop_poll_;  // the major-step loop's chunks between stop polls, learned across runs
  std::vector<Live> live_;
  std::vector<double> signals_, states_, inputs_;
  std::vector<int> u_offset_;
  std::unique_ptr<Integrator> integrator_;
  bool running_ = false;
  long rhs_evals_ = 0;
  std::string linear_solver_;
  // Set by Rhs when a block refuses, so Run can name it.
  int rhs_block_ = -1;
  int rhs_status_ = 0;
  double rhs_t_ = 0;  // the time of the refusing call
  std::string rhs_message_;

  // The hot loop's program, built once: plain pointers, no lookups, no strings.
  // One input element copied before a call: *dst = *src.
  struct Copy {
    double* dst;
    const double* src;
  };
  // One call per firing: output() (or step(), output and update at once, ABI 1.1) in the output
  // pass, update() in the update pass. A block whose connected inputs are one contiguous run of
  // the signal vector, in port order, reads them there (u points into the signals, no copies);
  // the others get their elements copied into their input buffer first (feedthrough inputs
  // before output(), the others before update(); the feedthrough ones are still current then,
  // their sources come earlier in the order).
  struct Op {
    // output(handle, t, x, nx, u, nu, y, ny)
    cicada_block handle;
    cicada_status (*output)(cicada_block, double, const double*, int32_t, const double*, int32_t, double*, int32_t);
    double* x;
    const double* u;
    double* y;
    int32_t nx, nu, ny;
    // step(handle, t, u, nu, y, ny): discrete blocks whose inputs are all feedthrough, output
    // and update in one call (ABI 1.1); update(handle, t, u, nu) for the others. The arguments
    // are repeated so that each call site loads its own (no shuffling between call paths).
    cicada_status (*step)(cicada_block, double, const double*, int32_t, double*, int32_t);
    cicada_status (*update)(cicada_block, double, const double*, int32_t);
    // advance(handle, t, u, nu, t_next, y, ny): update, then the output for the next step (ABI
    // 1.2), for discrete blocks that fire every step with no feedthrough input; in adv_ops_.
    cicada_status (*advance)(cicada_block, double, const double*, int32_t, double, double*, int32_t);
    cicada_block s_handle;
    const double* s_u;
    double* s_y;
    int32_t s_nu, s_ny;
    const Copy* copy_begin;
    const Copy* copy_end;
    long period;    // major steps between firings (1 for continuous blocks)
    long next_hit;  // the next major step at which it fires
    int block;
    bool discrete;  // fires at sample hits only and holds its output in between
    // A discrete block whose outputs reach, through any path, a block with continuous states: its
    // hit changes what the integrator integrates, so the integrator restarts there. A hit of any
    // other (an objective, a data fit, a logger) leaves the integration alone.
    bool restarts;
  };
  std::vector<Op> out_ops_;  // evaluation order, every block
  std::vector<Op> upd_ops_;  // evaluation order, discrete blocks without step or advance
  // Blocks that advance: their update and next output in one call at the very end of a step,
  // after every other block has read this step's signals (and the integrator has used them). Their
  // output at t0 is written before the first step; the output pass skips them.
  std::vector<Op> adv_ops_;
  std::vector<Copy> copies_;
  struct RangeElement {  // one signal element with its safe range
    const double* v;
    double lo, hi;
  };
  std::vector<RangeElement> range_elements_;
  int n_finite_ = 0;  // signals [0, n_finite_) get the finiteness test; the rest have finite ranges
  void BuildProgram();
  struct PendingOp;  // an op whose copies are not placed yet
  PendingOp PlanOp(int block, bool reaches_states, std::vector<std::pair<int, int>>& copies);
  void KeepUpdateForReaders(std::vector<PendingOp>& pending) const;
  void PlaceOps(const std::vector<PendingOp>& pending, const std::vector<std::pair<int, int>>& copies);
  std::vector<bool> ReachesStates() const;
  // Tunables grouped by block, so SetTunables makes one call per block.
  struct TunableBatch {
    int block;
    std::vector<int32_t> index;
    std::vector<int> slot;
    std::vector<double> values;
  };
  std::vector<TunableBatch> tunable_batches_;

  // The loop kernel in use, with the handles and C-table entries it calls (in its order).
  std::shared_ptr<const LoopKernel> kernel_;
  std::vector<void*> kernel_handles_, kernel_functions_;
  Outcome kernel_result_;  // what KernelCheck found
};

}  // namespace cicada::runtime
