// Random excitation of the quadrotor for the RBF-backstepping training data (thesis 5.1.3.1: "the
// full model was excited using random inputs"). Protocol and every choice:
// docs/rbf-backstepping-data.md.
//
// Why a controller and not a trajectory: open loop, a zero-mean random torque makes roll, pitch
// and yaw random walks (the rotational drag damps the rates, not the angles), so an 80 s flight
// tilts past any bound for some seeds. This block therefore reads the attitude and rates and adds
// a weak PD on roll and pitch (and a weak one on yaw) to the random perturbations:
//
//   U1 = m g + n1
//   U2 = -kp_att phi   - kd_att phid   + n2
//   U3 = -kp_att theta - kd_att thetad + n3
//   U4 = -kp_yaw psi   - kd_yaw psid   + n4
//
// n_i is piecewise constant: a new value uniform in [-a_i, a_i] every `hold` seconds, held in
// between. No position or velocity feedback: the translational states drift freely (damped only by
// the plant's drag), which is what the drag networks need to see. The stream is std::mt19937_64
// seeded with cicada::numerics::DeriveSeed(seed, 0) and a raw-bits uniform (the top 53 bits), so
// the sequence is the same on every platform.
#include <cicada/plugin.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>

#include "cicada/numerics/optimization/seed.hpp"

class RandomExcitation : public cicada::Controller {
 public:
  static constexpr const char* kName = "random_excitation";

  static void Declare(cicada::Spec<RandomExcitation>& s) {
    s.Summary(
        "Random excitation around hover for identification data (thesis 5.1.3.1): held uniform "
        "perturbations of U1..U4 plus a weak attitude PD that keeps an open-ended flight upright");
    s.Input("attitude", 3, "rad").Doc("[phi, theta, psi] from the plant");
    s.Input("rates", 3, "rad/s").Doc("[phid, thetad, psid] from the plant");
    s.Output("U", 4, "N|N m")
        .DependsOn({"attitude", "rates"})
        .Doc("[U1 thrust N, U2 roll torque N m, U3 pitch torque N m, U4 yaw torque N m] "
             "(torques mode of the quadrotor plant)");
    s.Integer("seed", &RandomExcitation::seed_, 1).Bounds(0, 2147483647)
        .Doc("master seed of the perturbation stream (cicada::numerics::DeriveSeed(seed, 0))");
    s.Real("dt", &RandomExcitation::dt_, 0.004).Bounds(1e-6, 1e6).Unit("s")
        .Doc("sample period of the feedback (250 Hz by default, the data rate of 5.1.3.1)");
    s.Real("hold", &RandomExcitation::hold_, 0.2).Bounds(1e-6, 1e6).Unit("s")
        .Doc("a new perturbation every hold seconds (a whole multiple of dt), held in between");
    s.Real("a1", &RandomExcitation::a1_, 1.0).Bounds(0, 1e6).Unit("N")
        .Doc("amplitude of the thrust perturbation: U1 = m g + uniform(-a1, a1)");
    s.Real("a2", &RandomExcitation::a2_, 0.02).Bounds(0, 1e6).Unit("N m")
        .Doc("amplitude of the roll-torque perturbation");
    s.Real("a3", &RandomExcitation::a3_, 0.02).Bounds(0, 1e6).Unit("N m")
        .Doc("amplitude of the pitch-torque perturbation");
    s.Real("a4", &RandomExcitation::a4_, 0.01).Bounds(0, 1e6).Unit("N m")
        .Doc("amplitude of the yaw-torque perturbation");
    s.Real("kp_att", &RandomExcitation::kp_att_, 0.1).Bounds(0, 1e6).Unit("N m/rad")
        .Doc("weak proportional gain on roll and pitch (0: open loop)");
    s.Real("kd_att", &RandomExcitation::kd_att_, 0.02).Bounds(0, 1e6).Unit("N m s/rad")
        .Doc("derivative gain on the roll and pitch rates");
    s.Real("kd_yaw", &RandomExcitation::kd_yaw_, 0.0).Bounds(0, 1e6).Unit("N m s/rad")
        .Doc("damping on the yaw rate (0: the plant's Kpsi alone damps psid)");
    s.Real("kp_yaw", &RandomExcitation::kp_yaw_, 0.02).Bounds(0, 1e6).Unit("N m/rad")
        .Doc("weak proportional gain pulling yaw back to 0 (keeps psi bounded)");
    s.Real("m", &RandomExcitation::m_, 1.0).Bounds(1e-6, 1e6).Unit("kg").Doc("mass (Table 11)");
    s.Real("g", &RandomExcitation::g_, 9.81).Bounds(0, 100).Unit("m/s^2").Doc("gravity (Table 11)");
    s.SampleTime("dt");
  }

  void DoInit(double, double*) override {
    const double ratio = hold_ / dt_;
    steps_per_hold_ = static_cast<long>(std::llround(ratio));
    if (steps_per_hold_ < 1 || std::fabs(ratio - steps_per_hold_) > 1e-9 * ratio)
      throw std::invalid_argument("hold = " + std::to_string(hold_) +
                                  " s is not a whole multiple of dt = " + std::to_string(dt_) + " s");
    a_ = {a1_, a2_, a3_, a4_};
    rng_.seed(cicada::numerics::DeriveSeed(static_cast<uint64_t>(seed_), 0));
    k_ = 0;
    Draw();
  }

  void DoReset() override {}

  void DoOutput(double, const double*, const double* in, double* out) override {
    // in = [phi theta psi | phid thetad psid]
    out[0] = m_ * g_ + n_[0];
    out[1] = -kp_att_ * in[0] - kd_att_ * in[3] + n_[1];
    out[2] = -kp_att_ * in[1] - kd_att_ * in[4] + n_[2];
    out[3] = -kp_yaw_ * in[2] - kd_yaw_ * in[5] + n_[3];
  }

  // After the sample's output: count the sample, draw the next perturbation at a hold boundary.
  void DoUpdate(double, const double*) override {
    if (++k_ % steps_per_hold_ == 0) Draw();
  }

 private:
  double Uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }  // [0, 1)
  void Draw() {
    for (int i = 0; i < 4; ++i) n_[i] = a_[i] * (2.0 * Uniform() - 1.0);
  }

  int seed_ = 1;
  double a1_, a2_, a3_, a4_, dt_, hold_, kp_att_, kd_att_, kd_yaw_, kp_yaw_, m_, g_;
  std::array<double, 4> a_{}, n_{};
  long steps_per_hold_ = 1, k_ = 0;
  std::mt19937_64 rng_;
};

CICADA_PLUGIN("random_inputs", RandomExcitation)
