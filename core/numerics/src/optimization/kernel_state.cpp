// Checkpoint state of the population kernels (PSO, CPSO, GA): everything a run changes after
// construction, the generators included, so that a kernel constructed again with the same box,
// options and seed and then loaded continues bit for bit. What construction fixes (bounds,
// encoding, options other than the ones a run changes) is not written; the sizes are, and a
// reader refuses a state whose sizes differ from the kernel's.
#include <cstddef>

#include "cicada/numerics/optimization/cpso.hpp"
#include "cicada/numerics/optimization/genetic_algorithm.hpp"
#include "cicada/numerics/optimization/pso.hpp"

namespace cicada::numerics {
namespace {

StopReason ReadStop(StateReader& r) {
  int s = 0;
  r.Get(s);
  if (s < static_cast<int>(StopReason::None) || s > static_cast<int>(StopReason::Budget))
    StateReader::Mismatch("a stop reason");
  return static_cast<StopReason>(s);
}

void PutHistory(StateWriter& w, const std::vector<GenerationRecord>& h) {
  w.Put(static_cast<int64_t>(h.size()));
  for (const auto& g : h) w.Put(g.generation), w.Put(g.evaluations), w.Put(g.best);
}

void GetHistory(StateReader& r, std::vector<GenerationRecord>& h) {
  int64_t n = 0;
  r.Get(n);
  if (n < 0) StateReader::Mismatch("a history");
  h.assign(static_cast<size_t>(n), GenerationRecord{});
  for (auto& g : h) r.Get(g.generation), r.Get(g.evaluations), r.Get(g.best);
}

}  // namespace

void AdaptiveInertia::SaveState(StateWriter& w) const {
  w.Put(w_);
  w.Put(counter_);
}

void AdaptiveInertia::LoadState(StateReader& r) {
  r.Get(w_);
  r.Get(counter_);
}

void ParticleSwarm::SaveState(StateWriter& w) const {
  w.Tag("pso-swarm 1");
  w.Put(options_.max_evaluations);  // LimitEvaluations changes it during a cooperative run
  w.Put(rng_);
  w.Put(own_inertia_.p != nullptr);
  if (own_inertia_.p) own_inertia_.p->SaveState(w);
  w.Put(improved_);
  w.Put(x_), w.Put(v_), w.Put(pbest_x_), w.Put(pbest_f_), w.Put(gbest_x_);
  w.Put(gbest_f_), w.Put(success_rate_);
  w.Put(generation_), w.Put(evaluations_), w.Put(stalled_), w.Put(static_cast<int>(stop_));
  PutHistory(w, history_);
}

void ParticleSwarm::LoadState(StateReader& r) {
  r.Tag("pso-swarm 1");
  r.Get(options_.max_evaluations);
  r.Get(rng_);
  bool stateful = false;
  r.Get(stateful);
  if (stateful != (own_inertia_.p != nullptr)) StateReader::Mismatch("the inertia schedule");
  if (own_inertia_.p) own_inertia_.p->LoadState(r);
  r.Get(improved_);
  r.Get(x_), r.Get(v_), r.Get(pbest_x_), r.Get(pbest_f_), r.Get(gbest_x_);
  r.Get(gbest_f_), r.Get(success_rate_);
  r.Get(generation_), r.Get(evaluations_), r.Get(stalled_);
  stop_ = ReadStop(r);
  GetHistory(r, history_);
}

void CooperativeSwarm::SaveState(StateWriter& w) const {
  w.Tag("cpso 1");
  w.Put(static_cast<int64_t>(swarms_.size()));
  for (const auto& s : swarms_) s.SaveState(w);
  w.Put(candidates_);
  w.Put(batch_), w.Put(current_);
  w.Put(context_), w.Put(best_x_), w.Put(best_f_), w.Put(joined_pending_);
  w.Put(evaluations_), w.Put(iteration_), w.Put(iteration_start_best_), w.Put(stalled_);
  w.Put(static_cast<int>(stop_));
  PutHistory(w, history_);
  w.Put(changes_), w.Put(seen_changes_), w.Put(resets_);
}

void CooperativeSwarm::LoadState(StateReader& r) {
  r.Tag("cpso 1");
  int64_t n = 0;
  r.Get(n);
  if (n != static_cast<int64_t>(swarms_.size())) StateReader::Mismatch("the number of swarms");
  for (auto& s : swarms_) s.LoadState(r);
  r.Get(candidates_);
  r.Get(batch_), r.Get(current_);
  if (current_ < 0 || current_ >= n_swarms() || batch_ < 0 || batch_ > candidates_.rows())
    StateReader::Mismatch("the current batch");
  r.Get(context_), r.Get(best_x_), r.Get(best_f_), r.Get(joined_pending_);
  r.Get(evaluations_), r.Get(iteration_), r.Get(iteration_start_best_), r.Get(stalled_);
  stop_ = ReadStop(r);
  GetHistory(r, history_);
  r.Get(changes_), r.Get(seen_changes_), r.Get(resets_);
  const size_t k = swarms_.size();
  if (changes_.size() != k || seen_changes_.size() != k || resets_.size() != k)
    StateReader::Mismatch("the per-swarm counters");
}

void GeneticAlgorithm::SaveState(StateWriter& w) const {
  w.Tag("ga 1");
  w.Put(rng_);
  w.Put(pop_codes_), w.Put(cand_codes_), w.Put(elite_rows_);
  w.Put(pop_x_), w.Put(cand_x_), w.Put(pop_f_), w.Put(best_x_);
  w.Put(best_f_), w.Put(sigma_scale_);
  w.Put(generation_), w.Put(evaluations_), w.Put(stalled_), w.Put(static_cast<int>(stop_));
  w.Put(static_cast<int64_t>(history_.size()));
  for (const auto& g : history_)
    w.Put(g.generation), w.Put(g.evaluations), w.Put(g.best), w.Put(g.mean), w.Put(g.sigma_scale);
}

void GeneticAlgorithm::LoadState(StateReader& r) {
  r.Tag("ga 1");
  r.Get(rng_);
  r.Get(pop_codes_), r.Get(cand_codes_), r.Get(elite_rows_);
  // The population and the batch change size between generation 0 and the rest.
  r.GetResized(pop_x_), r.GetResized(cand_x_), r.GetResized(pop_f_);
  r.Get(best_x_);
  const size_t n = static_cast<size_t>(dim());
  if (pop_codes_.size() != static_cast<size_t>(pop_x_.rows()) * n ||
      cand_codes_.size() != static_cast<size_t>(cand_x_.rows()) * n || pop_f_.size() != pop_x_.rows())
    StateReader::Mismatch("the population");
  for (int e : elite_rows_)
    if (e < 0 || e >= pop_x_.rows()) StateReader::Mismatch("the elite");
  r.Get(best_f_), r.Get(sigma_scale_);
  r.Get(generation_), r.Get(evaluations_), r.Get(stalled_);
  stop_ = ReadStop(r);
  int64_t h = 0;
  r.Get(h);
  if (h < 0) StateReader::Mismatch("a history");
  history_.assign(static_cast<size_t>(h), GaGenerationRecord{});
  for (auto& g : history_)
    r.Get(g.generation), r.Get(g.evaluations), r.Get(g.best), r.Get(g.mean), r.Get(g.sigma_scale);
}

}  // namespace cicada::numerics
