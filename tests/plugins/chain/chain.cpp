// A stiff chain of first-order tanks that gives its Jacobian pattern (ABI 1.3), for the sparse
// linear solver's tests: x0' = k0 (u - x0) - r x0^2, x_i' = k_i (x_{i-1} - x_i) - r x_i^2, with
// rates spread over four decades. The pattern is the lower bidiagonal; `bad_row` >= 0 adds that
// row to column 0 (a wrong pattern when outside the states), `pattern` = 0 gives none.
#include <cmath>
#include <vector>

#include <cicada/plugin.hpp>

class Chain : public cicada::Plant {
 public:
  static constexpr const char* kName = "test_chain";
  static void Declare(cicada::Spec<Chain>& s) {
    s.Summary("stiff chain of tanks with a Jacobian pattern (test block)");
    s.Integer("n", &Chain::n_, 6).Bounds(1, 64).Structural();
    s.Real("r", &Chain::r_, 0.5).Bounds(0, 10);
    s.Integer("bad_row", &Chain::bad_row_, -1).Bounds(-1, 1000);
    s.Integer("pattern", &Chain::pattern_, 1).Bounds(0, 1);
    s.Input("u");
    s.Output("y", "n").DependsOn({});
    s.States("n");
    s.Integrator("cvode");
  }
  void DoInit(double, double* x0) override {
    for (int i = 0; i < n_; ++i) x0[i] = 0.0;
  }
  void DoOutput(double, const double* x, const double*, double* y) override {
    for (int i = 0; i < n_; ++i) y[i] = x[i];
  }
  void DoDerivatives(double, const double* x, const double* u, double* xdot) override {
    for (int i = 0; i < n_; ++i) {
      const double k = std::pow(10.0, 4.0 * i / std::max(1, n_ - 1));
      xdot[i] = k * ((i == 0 ? u[0] : x[i - 1]) - x[i]) - r_ * x[i] * x[i];
    }
  }
  bool DoJacobianPattern(std::vector<int32_t>& col_ptr, std::vector<int32_t>& rows) const override {
    if (!pattern_) return false;
    col_ptr.assign(1, 0);
    for (int j = 0; j < n_; ++j) {
      rows.push_back(j);
      if (j + 1 < n_) rows.push_back(j + 1);
      if (j == 0 && bad_row_ >= 0) rows.push_back(bad_row_);
      col_ptr.push_back(static_cast<int32_t>(rows.size()));
    }
    return true;
  }

 private:
  int n_ = 6, bad_row_ = -1;
  double r_ = 0.5;
  int pattern_ = 1;
};

CICADA_PLUGIN("test_chain", Chain)
