#include "tasks/candidate_evaluation.hpp"

#include <cmath>

namespace cicada::runtime {

namespace {
// Keeps the final value of an objective signal.
class FinalValue : public StepObserver {
 public:
  FinalValue(int offset, int size) : offset_(offset), size_(size) {}
  void OnStep(long, double, const double* s) override {
    value_ = 0;
    for (int i = 0; i < size_; ++i) value_ += s[offset_ + i];
  }
  double value() const { return value_; }

 private:
  int offset_, size_;
  double value_ = NAN;
};
}  // namespace

Evaluated EvaluateOn(const ObjectiveSpec& objective, double divergence_penalty, GraphInstance& g, const double* x,
                     StepObserver* extra) {
  if (x) g.SetTunables(x);
  double fitness;
  Evaluated ev;
  ObserverList both;
  auto run = [&](StepObserver* own) {
    if (!extra) return g.Run(own);
    both.Add(own);
    both.Add(extra);
    return g.Run(&both);
  };
  if (objective.metric == "signal") {
    FinalValue fv(objective.signal_offset, objective.signal_size);
    ev.outcome = run(&fv);
    fitness = fv.value();
  } else {
    TrackingMetrics m(objective.pair);
    ev.outcome = run(&m);
    fitness = m.Scalar(objective.metric);
  }
  if (ev.outcome.reason == Outcome::Failed) throw RunError(ev.outcome.message);
  CandidateResult& c = ev.candidate;
  c.fitness = PenalisedFitness(ev.outcome, fitness, g.plan(), divergence_penalty);
  c.status = ev.outcome.reason == Outcome::Diverged ? CICADA_EVAL_DIVERGED : CICADA_EVAL_COMPLETE;
  if (!std::isfinite(c.fitness)) c.status = CICADA_EVAL_FAILED;
  return ev;
}

CandidateResult EvaluateCandidate(const Experiment& e, GraphInstance& g, const double* x) {
  return EvaluateOn(e.task.objective, e.task.divergence_penalty, g, x).candidate;
}

}  // namespace cicada::runtime
