// Benchmark objectives for the optimizers: the classic separable / non-separable functions and a
// partially separable grouped function in the style of the CEC'2013 large-scale suite (Li, Tang,
// Omidvar, Yang, Qin 2013), whose groups an optimizer such as cooperative PSO can be given.
//
// Every function is pure and reentrant (no state changes on evaluation, safe from many threads)
// and has its global minimum 0:
//   sphere      sum x_i^2                                           min at 0
//   rosenbrock  sum_{i<n} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2      min at (1, ..., 1)
//   rastrigin   10 n + sum x_i^2 - 10 cos(2 pi x_i)                  min at 0
//   ackley      -20 exp(-0.2 sqrt(mean x_i^2)) - exp(mean cos(2 pi x_i)) + 20 + e   min at 0
//   griewank    1 + sum x_i^2 / 4000 - prod cos(x_i / sqrt(i))  (i from 1)          min at 0
//   elliptic    sum 10^(6 (i-1)/(n-1)) x_i^2  (i from 1; n = 1: x_1^2)                 min at 0
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cicada::numerics {

using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

double Sphere(const VectorRef& x);
double Rosenbrock(const VectorRef& x);
double Rastrigin(const VectorRef& x);
double Ackley(const VectorRef& x);
double Griewank(const VectorRef& x);
double Elliptic(const VectorRef& x);

// The function each group of a GroupedFunction applies to its transformed variables.
enum class GroupBase { Sphere, Elliptic, Rastrigin, Rosenbrock, Ackley, Griewank };
const char* ToString(GroupBase b);
GroupBase GroupBaseFromString(const std::string& name);  // throws std::invalid_argument
// The base function by value; Rosenbrock shifted by 1 so that every base has its minimum at 0.
double EvaluateBase(GroupBase base, const VectorRef& z);

struct GroupedFunctionOptions {
  std::vector<int> group_sizes;           // D = their sum; every size >= 1
  GroupBase base = GroupBase::Elliptic;
  double shift_bound = 80;                // shifts o_i uniform in [-shift_bound, shift_bound]
  bool rotate = true;                     // a random orthogonal matrix per group
  bool permute = true;                    // variables assigned to groups by a random permutation
  uint64_t seed = 1;
};

// f(x) = sum_g base(R_g (x[S_g] - o[S_g]))
// where S_g are the indices of group g (contiguous blocks of group_sizes, or those blocks of a
// seeded random permutation of 0..D-1 when `permute`), o is the seeded shift and R_g a seeded
// random orthogonal matrix (Q of the QR factorisation of a standard Gaussian matrix, with the
// signs of R's diagonal moved into Q so that it is Haar-distributed; identity when !rotate).
// The minimum, 0, is at x = o. Variables of different groups do not interact, so the function is
// separable exactly along the declared groups.
class GroupedFunction {
 public:
  explicit GroupedFunction(GroupedFunctionOptions options);

  double operator()(const VectorRef& x) const;

  int dim() const { return static_cast<int>(shift_.size()); }
  int n_groups() const { return static_cast<int>(members_.size()); }
  // group_ids()[i] = the group of variable i, 0 .. n_groups()-1 (a cicada_problem's group_id).
  const std::vector<int>& group_ids() const { return group_id_; }
  const std::vector<int>& members(int g) const { return members_[static_cast<size_t>(g)]; }
  const Eigen::VectorXd& shift() const { return shift_; }  // the minimiser
  const Eigen::MatrixXd& rotation(int g) const { return rotation_[static_cast<size_t>(g)]; }
  const GroupedFunctionOptions& options() const { return options_; }

 private:
  GroupedFunctionOptions options_;
  std::vector<int> group_id_;
  std::vector<std::vector<int>> members_;
  Eigen::VectorXd shift_;
  std::vector<Eigen::MatrixXd> rotation_;
};

}  // namespace cicada::numerics
