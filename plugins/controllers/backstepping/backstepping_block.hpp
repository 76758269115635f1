// The block side of the quadrotor backstepping controllers: the ports, gains, model parameters
// and limits they all declare, and the sample-by-sample driving of the shared law
// (cicada/numerics/control/backstepping_law.hpp). `backstepping` uses it as is (h = 0); a variant that
// estimates the uncertainty h (e.g. `rbf_backstepping`, plugins/controllers/rbf_backstepping/)
// derives from it, declares its own extra parameters after DeclareLaw and overrides Estimate.
// docs/backstepping.md, docs/rbf-backstepping.md.
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>

#include <cicada/block.hpp>
#include <cicada/spec.hpp>

#include "cicada/numerics/control/backstepping_law.hpp"
#include "cicada/numerics/systems/quadrotor/quadrotor_model.hpp"
#include "common/quadrotor_controller.hpp"

namespace cicada_backstepping {

namespace q = cicada::numerics::quadrotor;
namespace law = cicada::numerics::backstepping;
namespace qc = cicada_quadrotor;

// The law reads its input vector in the layout of the ports DeclareLaw declares.
static_assert(law::kPosRef == qc::kPosRef && law::kVelRef == qc::kVelRef && law::kAccRef == qc::kAccRef &&
                  law::kYawRef == qc::kYawRef && law::kPos == qc::kPos && law::kAtt == qc::kAtt &&
                  law::kVel == qc::kVel && law::kRates == qc::kRates && law::kNumInputs == qc::kNumInputs,
              "backstepping_law.hpp InputIndex and common/quadrotor_controller.hpp disagree");

class BacksteppingBlock : public cicada::Controller {
 public:
  // Ports, the twelve gains (tunable, group "backstepping"), dt, the angle-derivative mode, the
  // model parameters (Table 11 defaults) and the limits, in this order; then the sample time.
  // The caller sets Summary and Version first and may declare more parameters after.
  template <class T>
  static void DeclareLaw(cicada::Spec<T>& s) {
    const q::Params p;  // Table 11 defaults, shared with the quadrotor plant
    qc::DeclareInputs(s, "read by the attitude laws (z_b = v - eta', eqs. 86-96) and the "
                         "model term f (eq. 74)");
    qc::ReadsAllInputs(s.Output("U", 4, "N; N m"))
        .Doc("[U1 thrust N, U2 roll torque N m, U3 pitch torque N m, U4 yaw torque N m], each "
             "clamped to its limits; for the quadrotor plant's input_mode = \"torques\"");

    // Gains: channel x (k1, k2), y (k3, k4), z (k5, k6), phi (k7, k8), theta (k9, k10),
    // psi (k11, k12). Defaults hand-set for the 0.1 s sample time (docs/backstepping.md).
    static const law::Settings kDefaults{};
    static const char* kDocs[12] = {
        "x: error gain of the first step, v1 = xd' + k1 z1 (eq. 93)",
        "x: gain on z2 = v1 - x' (eq. 96, +k2 z2 per ERRATA B1)",
        "y: error gain of the first step", "y: gain on z4",
        "z: error gain of the first step", "z: gain on z6",
        "phi: error gain of the first step", "phi: gain on z8",
        "theta: error gain of the first step", "theta: gain on z10",
        "psi: error gain of the first step", "psi: gain on z12"};
    static double BacksteppingBlock::*const kGainMembers[12] = {
        &BacksteppingBlock::k1_, &BacksteppingBlock::k2_,  &BacksteppingBlock::k3_,
        &BacksteppingBlock::k4_, &BacksteppingBlock::k5_,  &BacksteppingBlock::k6_,
        &BacksteppingBlock::k7_, &BacksteppingBlock::k8_,  &BacksteppingBlock::k9_,
        &BacksteppingBlock::k10_, &BacksteppingBlock::k11_, &BacksteppingBlock::k12_};
    for (int i = 0; i < 12; ++i)
      s.Real("k" + std::to_string(i + 1), kGainMembers[i], kDefaults.k[i])
          .Bounds(0.01, 50)
          .Tunable("backstepping")
          .Doc(kDocs[i]);

    s.Real("dt", &BacksteppingBlock::dt_, 0.1).Bounds(1e-6, 1e6).Unit("s")
        .Doc("sample period (thesis 5.1.3.3: 0.1 s)");
    s.String("desired_angle_derivatives", &BacksteppingBlock::deriv_mode_, "rate")
        .Choices({"zero", "rate", "rate_and_acceleration"})
        .Doc("phi_d, theta_d, psi_d first/second derivatives in the attitude laws: zero; backward "
             "difference of the rate at the controller rate with zero acceleration; or both by "
             "backward differences");

    s.Real("m", &BacksteppingBlock::m_, p.m).Bounds(1e-6, 1e6).Unit("kg").Doc("model mass (Table 11)");
    s.Real("g", &BacksteppingBlock::g_, p.g).Bounds(0, 100).Unit("m/s^2").Doc("model gravity");
    s.Real("l", &BacksteppingBlock::l_, p.l).Bounds(1e-6, 100).Unit("m")
        .Doc("arm length (only for Omega_r from the last U)");
    s.Real("Ix", &BacksteppingBlock::Ix_, p.Ix).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("model inertia x_B");
    s.Real("Iy", &BacksteppingBlock::Iy_, p.Iy).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("model inertia y_B");
    s.Real("Iz", &BacksteppingBlock::Iz_, p.Iz).Bounds(1e-9, 1e6).Unit("kg m^2").Doc("model inertia z_B");
    s.Real("Jr", &BacksteppingBlock::Jr_, p.Jr).Bounds(0, 1e3).Unit("kg m^2")
        .Doc("rotor inertia (gyroscopic term of f, eq. 74); 0 drops it");
    s.Real("b", &BacksteppingBlock::b_, p.b).Bounds(1e-12, 1e3).Unit("N s^2").Doc("thrust coefficient");
    s.Real("d", &BacksteppingBlock::d_, p.d).Bounds(1e-12, 1e3).Unit("N m s^2").Doc("drag-torque coefficient");

    s.Real("u1_min", &BacksteppingBlock::u1_min_, kDefaults.u1_min).Bounds(0, 1e6).Unit("N")
        .Doc("lowest thrust");
    s.Real("u1_max", &BacksteppingBlock::u1_max_, kDefaults.u1_max).Bounds(0, 1e6).Unit("N")
        .Doc("highest thrust (default 4 b w_max^2 with Table 11 b and w_max = 400 rad/s)");
    s.Real("torque_max", &BacksteppingBlock::tau_max_, kDefaults.torque_max).Bounds(0, 1e6)
        .Unit("N m").Doc("|U2|, |U3| limit (default l b w_max^2)");
    s.Real("yaw_torque_max", &BacksteppingBlock::tau_psi_max_, kDefaults.yaw_torque_max)
        .Bounds(0, 1e6).Unit("N m").Doc("|U4| limit (default 2 d w_max^2)");
    s.Real("max_tilt", &BacksteppingBlock::max_tilt_, kDefaults.max_tilt).Bounds(1e-3, 1.5)
        .Unit("rad").Doc("desired roll and pitch from eq. (83) are clamped to [-max_tilt, max_tilt]");
    s.Real("min_tilt_cos", &BacksteppingBlock::min_cos_, kDefaults.min_tilt_cos).Bounds(1e-3, 1)
        .Unit("1").Doc("cos(phi) cos(theta) in the U1 law is floored at this value");
    s.SampleTime("dt");
  }

  void DoInit(double, double*) override {
    if (!(u1_min_ <= u1_max_))
      throw std::invalid_argument("u1_min = " + qc::Num(u1_min_) + " exceeds u1_max = " + qc::Num(u1_max_));
    law::Settings& s = settings_;
    s.model = q::Params{};
    s.model.m = m_; s.model.g = g_; s.model.l = l_; s.model.Ix = Ix_; s.model.Iy = Iy_;
    s.model.Iz = Iz_; s.model.Jr = Jr_; s.model.b = b_; s.model.d = d_;
    s.model.w_min = 0.0;
    s.model.w_max = 1e9;  // Omega_r estimate: no clamp
    const double kk[12] = {k1_, k2_, k3_, k4_, k5_, k6_, k7_, k8_, k9_, k10_, k11_, k12_};
    std::copy(kk, kk + 12, s.k);
    s.dt = dt_;
    s.derivatives = deriv_mode_ == "zero"   ? law::AngleDerivatives::kZero
                    : deriv_mode_ == "rate" ? law::AngleDerivatives::kRate
                                            : law::AngleDerivatives::kRateAndAcceleration;
    s.u1_min = u1_min_; s.u1_max = u1_max_; s.torque_max = tau_max_;
    s.yaw_torque_max = tau_psi_max_; s.max_tilt = max_tilt_; s.min_tilt_cos = min_cos_;
    mem_ = law::Memory{};
  }

  void DoReset() override { mem_ = law::Memory{}; }

  void DoOutput(double, const double*, const double* in, double* out) override {
    law::Memory next;
    Evaluate(in, out, &next);
  }

  // At the sample hit, after DoOutput: commit the desired-angle history and Omega_r.
  void DoUpdate(double t, const double* in) override {
    double U[4];
    DoStep(t, in, U);
  }

  // DoOutput then DoUpdate with one evaluation of the law (the host's step, every sample hit).
  void DoStep(double, const double* in, double* out) {
    law::Memory next;
    Evaluate(in, out, &next);
    mem_ = next;
  }

 protected:
  // The uncertainty estimate h = [h_x h_y h_z h_phi h_theta h_psi] (accelerations, m/s^2 and
  // rad/s^2) at this sample's inputs (qc::kPos, ... layout); changes nothing. Standard
  // backstepping: zero.
  virtual void Estimate(const double* in, q::Vector6* h) const {
    (void)in;
    h->setZero();
  }

 private:
  // U and the state after this sample from this sample's inputs and the committed state.
  void Evaluate(const double* in, double* U, law::Memory* next) const {
    q::Vector6 h;
    Estimate(in, &h);
    law::Law(settings_, in, h, mem_, U, next);
  }

  double k1_, k2_, k3_, k4_, k5_, k6_, k7_, k8_, k9_, k10_, k11_, k12_;
  double dt_;
  std::string deriv_mode_;
  double m_, g_, l_, Ix_, Iy_, Iz_, Jr_, b_, d_;
  double u1_min_, u1_max_, tau_max_, tau_psi_max_, max_tilt_, min_cos_;
  law::Settings settings_;
  law::Memory mem_;
};

}  // namespace cicada_backstepping
