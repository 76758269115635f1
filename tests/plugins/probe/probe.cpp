// Test blocks: a width-configurable gain, a discrete sample-and-hold probe, and a block that
// fails or diverges on demand. None of them is installed.
#include <cmath>
#include <stdexcept>

#include <cicada/plugin.hpp>

// y = k * u, elementwise, with feedthrough; the width is structural.
class Gain : public cicada::Controller {
 public:
  static constexpr const char* kName = "test_gain";
  static void Declare(cicada::Spec<Gain>& s) {
    s.Summary("y = k u (test block)");
    s.Integer("width", &Gain::width_, 1).Bounds(1, 16).Structural();
    s.Real("k", &Gain::k_, 1.0).Bounds(-10, 10).Tunable("gain");
    s.Real("offset", &Gain::offset_, 0.0);
    s.Input("u", "width");
    s.Output("y", "width").DependsOn({"u"});
  }
  void DoOutput(double, const double*, const double* u, double* y) override {
    for (int i = 0; i < width_; ++i) y[i] = k_ * u[i] + offset_;
  }

 private:
  int width_ = 1;
  double k_ = 1, offset_ = 0;
};

// Discrete sample-and-hold: at each hit, y = u; counts its hits.
class Hold : public cicada::Controller {
 public:
  static constexpr const char* kName = "test_hold";
  static void Declare(cicada::Spec<Hold>& s) {
    s.Summary("sample and hold (test block)");
    s.Real("dt", &Hold::dt_, 0.1).Bounds(1e-6, 1e6);
    s.SampleTime("dt");
    s.Input("u");
    s.Output("y").DependsOn({"u"});
    s.Output("hits").DependsOn({});
  }
  void DoInit(double, double*) override { hits_ = 0; }
  void DoOutput(double, const double*, const double* u, double* y) override {
    y[0] = u[0];
    y[1] = hits_;
  }
  void DoUpdate(double, const double*) override { ++hits_; }

 private:
  double dt_ = 0.1;
  double hits_ = 0;
};

// A continuous source y = t that fails, diverges or rejects its parameters when asked.
class Faulty : public cicada::Trajectory {
 public:
  static constexpr const char* kName = "test_faulty";
  static void Declare(cicada::Spec<Faulty>& s) {
    s.Summary("misbehaves on purpose (test block)");
    s.String("mode", &Faulty::mode_, "none").Choices({"none", "error", "nan", "range", "reject"});
    s.Real("at", &Faulty::at_, 1.0).Doc("time from which it misbehaves");
    s.Real("level", &Faulty::level_, 0.0).Bounds(-100, 100).Tunable("faulty");
    s.Integer("message_bytes", &Faulty::message_bytes_, 0).Bounds(0, 100000000)
        .Doc("that many 'z's appended to its error's text (a plugin that writes megabytes)");
    s.Output("y").SafeRange(-50, 50);
  }
  void DoInit(double, double*) override {
    if (mode_ == "reject" && level_ > 0) throw cicada::Discard("level > 0 is not allowed" + Padding());
  }
  void DoOutput(double t, const double*, const double*, double* y) override {
    y[0] = t + level_;
    if (t < at_) return;
    if (mode_ == "error") throw std::runtime_error("sensor exploded" + Padding());  // the host says when
    if (mode_ == "nan") y[0] = std::nan("");
    if (mode_ == "range") y[0] = 1e3;
  }

 private:
  std::string Padding() const { return std::string(static_cast<size_t>(message_bytes_), 'z'); }
  std::string mode_ = "none";
  double at_ = 1, level_ = 0;
  int message_bytes_ = 0;
};

// A plant with two outputs, a = x_1 (or t without states) and b = 2 a, that are never fed through,
// and dx_i/dt = u. From time `at` it makes the output `port` non-finite (fault "output") or the
// last state's derivative (fault "derivative"), or its derivatives throw (fault "error"): the host
// must name it, and that port, even when blocks before it in the config read the bad value.
class NanPlant : public cicada::Plant {
 public:
  static constexpr const char* kName = "test_nan_plant";
  static void Declare(cicada::Spec<NanPlant>& s) {
    s.Summary("goes non-finite on demand, on a chosen output or derivative (test block)");
    s.Integer("states", &NanPlant::states_, 0).Bounds(0, 4).Structural();
    s.String("fault", &NanPlant::fault_, "none").Choices({"none", "output", "derivative", "error"});
    s.String("port", &NanPlant::port_, "b").Choices({"a", "b"});
    s.Real("at", &NanPlant::at_, 1.0).Doc("time from which it misbehaves");
    s.Input("u");
    s.Output("a").DependsOn({});
    s.Output("b").DependsOn({});
    s.States("states");
  }
  void DoInit(double, double* x0) override {
    for (int i = 0; i < states_; ++i) x0[i] = 0;
  }
  void DoOutput(double t, const double* x, const double*, double* y) override {
    y[0] = states_ > 0 ? x[0] : t;
    y[1] = 2 * y[0];
    if (fault_ == "output" && t >= at_) y[port_ == "a" ? 0 : 1] = std::nan("");
  }
  void DoDerivatives(double t, const double*, const double* u, double* xdot) override {
    for (int i = 0; i < states_; ++i) xdot[i] = u[0];
    if (fault_ == "derivative" && states_ > 0 && t >= at_) xdot[states_ - 1] = std::nan("");
    if (fault_ == "error" && t >= at_) throw std::runtime_error("derivative exploded");
  }

 private:
  int states_ = 0;
  std::string fault_ = "none", port_ = "b";
  double at_ = 1;
};

// f(x) = sum_i (x_i - i)^2 over a vector parameter whose element groups depend on the
// configuration: element i belongs to group "g<i / group_size>".
class ShiftedSphere : public cicada::Objective {
 public:
  static constexpr const char* kName = "test_shifted_sphere";
  static void Declare(cicada::Spec<ShiftedSphere>& s) {
    s.Summary("sum (x_i - i)^2 with configuration-dependent groups (test block)");
    s.Integer("dim", &ShiftedSphere::dim_, 4).Bounds(1, 1000).Structural();
    s.Integer("group_size", &ShiftedSphere::group_size_, 2).Bounds(1, 1000).Structural();
    s.RealVector("x", &ShiftedSphere::x_, "dim", 0.0).Bounds(-10, 10).Tunable("x");
    s.Real("scale", &ShiftedSphere::scale_, 1.0);
    s.Output("f");
  }
  void DoOutput(double, const double*, const double*, double* y) override {
    double f = 0;
    for (int i = 0; i < dim_; ++i) f += (x_[i] - i) * (x_[i] - i);
    y[0] = scale_ * f;
  }
  std::string DoTunableGroups() const override {
    std::string g = "{\"x\": [";
    for (int i = 0; i < dim_; ++i) g += (i ? ",\"g" : "\"g") + std::to_string(i / group_size_) + "\"";
    return g + "]}";
  }

 private:
  int dim_ = 4, group_size_ = 2;
  std::vector<double> x_;
  double scale_ = 1;
};

CICADA_PLUGIN("test_probe", Gain, Hold, Faulty, NanPlant, ShiftedSphere)
