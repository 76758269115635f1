// Benchmark functions as objective blocks, so optimizers can be tried and compared without a
// plant: the decision vector is a tunable vector parameter `x`, the output `f` its value. An
// experiment tunes `x` with objective {"signal": "<name>.f"} over one step.
//
// The grouped function declares its groups once configured (tunable_groups), so cooperative PSO
// gets the true partition; the classic ones put every element in group "x".
#include <cicada/plugin.hpp>

#include "cicada/numerics/optimization/test_functions.hpp"

namespace {

using cicada::numerics::VectorRef;

// One classic function: its name, its usual search domain, and the function itself.
template <class Tag>
class Classic : public cicada::Objective {
 public:
  static constexpr const char* kName = Tag::kName;
  static void Declare(cicada::Spec<Classic>& s) {
    s.Summary(std::string(Tag::kSummary) + "; minimum 0");
    s.Integer("dim", &Classic::dim_, 10).Bounds(1, 100000).Structural().Doc("number of variables");
    s.RealVector("x", &Classic::x_, "dim", Tag::kStart)
        .Bounds(-Tag::kBound, Tag::kBound)
        .Tunable("x")
        .Doc("the decision vector (narrow its bounds in task.tunables.bounds)");
    s.Output("f").Doc("function value");
  }
  void DoOutput(double, const double*, const double*, double* y) override {
    y[0] = Tag::Evaluate(Eigen::Map<const Eigen::VectorXd>(x_.data(), dim_));
  }

 private:
  int dim_ = 10;
  std::vector<double> x_;
};

struct SphereTag {
  static constexpr const char* kName = "sphere";
  static constexpr const char* kSummary = "Sphere sum x_i^2 on [-5.12, 5.12]^n";
  static constexpr double kBound = 5.12, kStart = 1.0;
  static double Evaluate(const VectorRef& x) { return cicada::numerics::Sphere(x); }
};
struct RosenbrockTag {
  static constexpr const char* kName = "rosenbrock";
  static constexpr const char* kSummary = "Rosenbrock on [-2.048, 2.048]^n, minimum at (1, ..., 1)";
  static constexpr double kBound = 2.048, kStart = 0.0;
  static double Evaluate(const VectorRef& x) { return cicada::numerics::Rosenbrock(x); }
};
struct RastriginTag {
  static constexpr const char* kName = "rastrigin";
  static constexpr const char* kSummary = "Rastrigin on [-5.12, 5.12]^n";
  static constexpr double kBound = 5.12, kStart = 1.0;
  static double Evaluate(const VectorRef& x) { return cicada::numerics::Rastrigin(x); }
};
struct AckleyTag {
  static constexpr const char* kName = "ackley";
  static constexpr const char* kSummary = "Ackley on [-32.768, 32.768]^n";
  static constexpr double kBound = 32.768, kStart = 1.0;
  static double Evaluate(const VectorRef& x) { return cicada::numerics::Ackley(x); }
};
struct GriewankTag {
  static constexpr const char* kName = "griewank";
  static constexpr const char* kSummary = "Griewank on [-600, 600]^n";
  static constexpr double kBound = 600.0, kStart = 1.0;
  static double Evaluate(const VectorRef& x) { return cicada::numerics::Griewank(x); }
};

// The partially separable grouped function (shifted and rotated within groups, CEC'2013 style).
class Grouped : public cicada::Objective {
 public:
  static constexpr const char* kName = "grouped_function";
  static void Declare(cicada::Spec<Grouped>& s) {
    s.Summary("Partially separable: sum over groups of a shifted, rotated base function; groups declared");
    s.Integer("dim", &Grouped::dim_, 20).Bounds(1, 100000).Structural().Doc("number of variables");
    s.Integer("group_size", &Grouped::group_size_, 5).Bounds(1, 100000).Structural()
        .Doc("variables per group; must divide dim");
    s.String("base", &Grouped::base_, "elliptic")
        .Choices({"sphere", "elliptic", "rastrigin", "rosenbrock", "ackley", "griewank"})
        .Doc("the function each group applies");
    s.Integer("seed", &Grouped::seed_, 1).Bounds(0, 2147483647).Doc("seed of the shifts, rotations, permutation");
    s.Real("shift_bound", &Grouped::shift_bound_, 80.0).Bounds(0, 100).Doc("shifts uniform in [-b, b]");
    s.Boolean("rotate", &Grouped::rotate_, true).Doc("a random rotation inside each group");
    s.Boolean("permute", &Grouped::permute_, true).Doc("variables assigned to groups by a random permutation");
    s.RealVector("x", &Grouped::x_, "dim", 0.0).Bounds(-100, 100).Tunable("x").Doc("the decision vector");
    s.Output("f").Doc("function value; minimum 0 at the shift");
  }
  void DoConfigure() override {
    if (dim_ % group_size_ != 0)
      throw std::invalid_argument("group_size = " + std::to_string(group_size_) + " does not divide dim = " +
                                  std::to_string(dim_));
    cicada::numerics::GroupedFunctionOptions o;
    o.group_sizes.assign(dim_ / group_size_, group_size_);
    o.base = cicada::numerics::GroupBaseFromString(base_);
    o.shift_bound = shift_bound_;
    o.rotate = rotate_;
    o.permute = permute_;
    o.seed = static_cast<uint64_t>(seed_);
    function_ = std::make_unique<cicada::numerics::GroupedFunction>(o);
  }
  void DoOutput(double, const double*, const double*, double* y) override {
    y[0] = (*function_)(Eigen::Map<const Eigen::VectorXd>(x_.data(), dim_));
  }
  std::string DoTunableGroups() const override {
    std::string g = "{\"x\": [";
    const auto& ids = function_->group_ids();
    for (size_t i = 0; i < ids.size(); ++i) g += (i ? ",\"group" : "\"group") + std::to_string(ids[i]) + "\"";
    return g + "]}";
  }

 private:
  int dim_ = 20, group_size_ = 5, seed_ = 1;
  std::string base_ = "elliptic";
  double shift_bound_ = 80;
  bool rotate_ = true, permute_ = true;
  std::vector<double> x_;
  std::shared_ptr<const cicada::numerics::GroupedFunction> function_;  // immutable once built
};

using Sphere = Classic<SphereTag>;
using Rosenbrock = Classic<RosenbrockTag>;
using Rastrigin = Classic<RastriginTag>;
using Ackley = Classic<AckleyTag>;
using Griewank = Classic<GriewankTag>;

}  // namespace

CICADA_PLUGIN("test_functions", Sphere, Rosenbrock, Rastrigin, Ackley, Griewank, Grouped)
