// Genetic algorithm as an ask/tell kernel: the GA baseline of the thesis (section 5.2.4, Tables
// 13-15: "binary encoding, scattered crossover, and Gaussian mutation"), with elitism and the
// generation structure of MATLAB's ga (which the thesis used; its GA settings are not printed).
//
//   GeneticAlgorithm ga(box, options, seed);
//   while (!ga.done()) {
//     Eigen::VectorXd f(ga.batch_size());
//     for (int i = 0; i < ga.batch_size(); ++i) f[i] = objective(ga.candidates().row(i));
//     ga.Tell(f);
//   }
//
// The genotype. Each variable is a binary code; the chromosome is their concatenation.
//   * real variable j, b = bits_per_variable bits: code k in [0, 2^b - 1] decodes to
//       x = lower_j + k / (2^b - 1) * (upper_j - lower_j),
//     so both bounds are on the grid and the step is (upper_j - lower_j) / (2^b - 1).
//   * integer variable j with n = floor(upper_j) - ceil(lower_j) + 1 whole numbers:
//     b = ceil(log2 n) + 4 bits (0 bits when n = 1), and code k decodes to
//       x = ceil(lower_j) + floor(k * n / 2^b),
//     which is every whole number of the range and nothing else; each one is the image of
//     floor(2^b / n) or ceil(2^b / n) codes (within 1/16 of uniform).
//   * a real variable with lower_j == upper_j has 0 bits.
//
// One generation (after the initial one, which is P uniformly random chromosomes):
//   1. rank the population by fitness (non-finite = worst; ties by position);
//   2. the E best (elite_count) survive unchanged and are NOT re-evaluated;
//   3. n_x = round(crossover_fraction * (P - E)) crossover children and n_m = P - E - n_x mutation
//      children are made from 2 n_x + n_m parents, drawn by rank-scaled selection (expectation
//      proportional to 1/sqrt(rank), MATLAB's fitscalingrank) with stochastic uniform sampling
//      (or tournaments) and then shuffled;
//   4. scattered crossover: every bit of the child's chromosome comes from one of its two parents,
//      each with probability 1/2 (MATLAB's crossoverscattered, applied to the bit string);
//   5. Gaussian mutation in the decoded space (MATLAB's mutationgaussian): every variable of the
//      parent is decoded, moved by sigma_j * N(0, 1) with
//        sigma_j = scale * (1 - shrink * g / G) * (upper_j - lower_j),
//      (g = generations evaluated so far, G = the planned number of generations), clamped to the
//      bounds and re-encoded (rounded to the nearest grid point / whole number);
//   6. the P - E children are the next batch; the new population is the elite plus the children.
// So a run evaluates P + (G - 1)(P - E) candidates, unless the budget cuts it short.
//
// Same box, options and seed give the same run: the generator is std::mt19937_64, uniforms are
// built from its raw bits and normals from them by Box-Muller.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "cicada/numerics/optimization/pso.hpp"  // SearchBox, StopReason: the vocabulary the kernels share

namespace cicada::numerics {

enum class GaSelection {
  StochasticUniform,  // one spin with evenly spaced pointers over the scaled expectations
  Tournament,         // each parent is the best of tournament_size individuals drawn uniformly
};

struct GaOptions {
  int population_size = 50;  // P; MATLAB's default for up to 5 variables
  // E; -1 = ceil(0.05 * P), MATLAB's default. Must be < P.
  int elite_count = -1;
  double crossover_fraction = 0.8;  // share of the non-elite children made by crossover
  int bits_per_variable = 20;       // real variables; 1..52
  GaSelection selection = GaSelection::StochasticUniform;
  int tournament_size = 4;          // Tournament only
  // Gaussian mutation, MATLAB's Scale and Shrink: sigma starts at scale * range and shrinks
  // linearly to (1 - shrink) * scale * range at the last planned generation.
  double mutation_scale = 1.0;   // >= 0
  double mutation_shrink = 1.0;  // in [0, 1]
  // Stopping rules; whichever fires first ends the run.
  int max_generations = 100;  // generations evaluated, the initial one included; 0 = no limit
  // Stop after this many consecutive generations whose best improved by no more than
  // function_tolerance * max(1, |previous best|); 0 = off.
  int stall_generations = 0;
  double function_tolerance = 1e-6;
  // Total evaluations; the last generation is cut short to hit it exactly. 0 = no budget.
  int64_t max_evaluations = 0;
};

struct GaGenerationRecord {
  int generation;       // 0 = the initial random population
  int64_t evaluations;  // cumulative, this generation included
  double best;          // best fitness so far (the elite's)
  double mean;          // mean of the population's finite fitnesses (+inf if none)
  double sigma_scale;   // scale * (1 - shrink * g / G) used to breed this generation (0: initial)
};

class GeneticAlgorithm {
 public:
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  // Draws the initial population. Throws std::invalid_argument on an empty or unbounded box or on
  // options out of range.
  GeneticAlgorithm(SearchBox box, GaOptions options, uint64_t seed);

  int dim() const { return static_cast<int>(lower_.size()); }
  int population_size() const { return options_.population_size; }
  int elite_count() const { return elite_; }
  const GaOptions& options() const { return options_; }

  // [ask] The candidates awaiting evaluation are the first batch_size() rows of candidates():
  // P in generation 0, P - E after it, fewer when the budget cuts the last one short; 0 once done.
  int batch_size() const;
  const Matrix& candidates() const { return cand_x_; }

  // [tell] Fitnesses (minimised) of the batch, row by row; exactly batch_size() values. Non-finite
  // values count as +inf. Forms the new population, records the generation, checks the stopping
  // rules and, unless one fired, breeds the next batch.
  void Tell(const Eigen::Ref<const Eigen::VectorXd>& fitness);

  bool done() const { return stop_ != StopReason::None; }
  StopReason stop_reason() const { return stop_; }

  // The best candidate evaluated so far. Before the first tell: the first candidate, +inf.
  const Eigen::VectorXd& best_position() const { return best_x_; }
  double best_fitness() const { return best_f_; }

  // The current population (decoded) and its fitnesses; after generation 0 rows 0..E-1 are the
  // elite carried over. Before the first tell the fitnesses are +inf.
  const Matrix& population() const { return pop_x_; }
  const Eigen::VectorXd& population_fitness() const { return pop_f_; }

  int generation() const { return generation_; }  // generations evaluated so far
  int64_t evaluations() const { return evaluations_; }
  const std::vector<GaGenerationRecord>& history() const { return history_; }

  // The encoding (see the file comment). bits(j) is the code length of variable j.
  int bits(int j) const { return bits_[static_cast<size_t>(j)]; }
  int chromosome_bits() const;
  double Decode(int j, uint64_t code) const;
  uint64_t Encode(int j, double x) const;  // nearest grid point, clamped to the bounds

  // The planned number of generations G the mutation shrinks over: max_generations, else the
  // generations the budget allows, else 0 (no shrinking).
  int planned_generations() const { return planned_; }

  // Checkpoints, as ParticleSwarm's (kernel_state.cpp): population, batch, bests, generator.
  void SaveState(StateWriter& w) const;
  void LoadState(StateReader& r);

 private:
  double Uniform();  // [0, 1) from the raw bits
  double Normal();   // N(0, 1), Box-Muller
  int Index(int n);  // uniform in [0, n)
  uint64_t RandomCode(int j);
  std::vector<int> SelectParents(const std::vector<int>& order, int n);
  void Breed();
  void DecodeRow(const std::vector<uint64_t>& codes, Matrix& x, int row) const;
  void CheckStop(double previous_best);

  GaOptions options_;
  Eigen::VectorXd lower_, upper_;
  std::vector<bool> is_integer_;
  std::vector<int> bits_;
  std::vector<uint64_t> n_int_;  // integer variables: how many whole numbers
  int elite_ = 0, planned_ = 0;
  std::mt19937_64 rng_;

  // Chromosomes: one code per variable, row-major (individual * dim + j).
  std::vector<uint64_t> pop_codes_, cand_codes_;
  std::vector<int> elite_rows_;  // rows of the population that survive into the next one
  Matrix pop_x_, cand_x_;
  Eigen::VectorXd pop_f_, best_x_;
  double best_f_;
  double sigma_scale_ = 0;

  int generation_ = 0;
  int64_t evaluations_ = 0;
  int stalled_ = 0;
  StopReason stop_ = StopReason::None;
  std::vector<GaGenerationRecord> history_;
};

}  // namespace cicada::numerics
