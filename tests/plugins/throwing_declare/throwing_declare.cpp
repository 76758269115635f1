// A plugin whose component declares a parameter twice: the SDK's Declare() throws. The SDK's
// entry must refuse the library with the reason, and the host skip it naming the file.
#include <cicada/plugin.hpp>

class Twice : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "test_twice";
  static void Declare(cicada::Spec<Twice>& s) {
    s.Real("k", &Twice::k_, 1.0);
    s.Real("k", &Twice::k_, 2.0);
    s.Output("y");
  }
  void DoOutput(double, const double*, const double*, double* y) override { y[0] = k_; }

 private:
  double k_ = 1;
};

CICADA_PLUGIN("test_throwing_declare", Twice)
