// RBF-backstepping for the quadrotor (thesis section 5.1.2 with the networks of 5.1.3.2): the
// backstepping law of `backstepping` (cicada/numerics/control/backstepping_law.hpp, eq. 97 corrected per
// ERRATA B1-B3, Q8, Q14) with the uncertainty h = [h_x h_y h_z h_phi h_theta h_psi] of eqs. (77),
// (98) estimated at every sample by six symmetric-fuzzy-means RBF networks, each from the two
// states of its own axis, and subtracted in the law as an acceleration (ERRATA B3):
//   h_x = RBF_x(x, xd),  h_y = RBF_y(y, yd),  h_z = RBF_z(z, zd),
//   h_phi = RBF_phi(phi, phid),  h_theta = RBF_theta(theta, thetad),  h_psi = RBF_psi(psi, psid)
// (the inputs of configs/rbf_backstepping_fit_h*.json: axis_states[2i], [2i+1] of crm_residuals).
// docs/rbf-backstepping.md.
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <cicada/plugin.hpp>

#include "backstepping_block.hpp"
#include "cicada/numerics/learning/rbf_network.hpp"
#include "models/common/model_file.hpp"

namespace q = cicada::numerics::quadrotor;
namespace qc = cicada_quadrotor;

class RbfBackstepping : public cicada_backstepping::BacksteppingBlock {
 public:
  static constexpr const char* kName = "rbf_backstepping";

  static void Declare(cicada::Spec<RbfBackstepping>& s) {
    s.Summary(
        "RBF-backstepping on the quadrotor CRM (thesis 5.1.2-5.1.3): the backstepping laws of "
        "eq. (97) (ERRATA B1-B3, Q8, Q14) minus the uncertainty h of eq. (98) estimated by six "
        "trained RBF networks (fit-task model.json files), each from its own axis' position and "
        "rate. Discrete, zero-order hold");
    s.Version("1.0.0");
    DeclareLaw(s);
    for (int i = 0; i < 6; ++i)
      s.String(kModelParams[i], FileMember(i), std::string(kDefaultDir) + kFiles[i])
          .File({"none"})
          .Doc(std::string("model.json of the network for ") + kAxes[i] + " = RBF(" +
               kInputs[i] + ") (2 inputs in that order, 1 output, an acceleration); relative "
               "paths are taken from the config's folder (the default: configs/models/ for a config in "
               "configs/); \"none\": no "
               "network, " + kAxes[i] + " = 0 (standard backstepping on this channel)");
    s.String("outside_training_range", &RbfBackstepping::outside_, "clamp")
        .Choices({"clamp", "extrapolate"})
        .Doc("a network input outside the range it was trained on (the model file's input_min, "
             "input_max): clamp it to that range (hold the estimate at the edge of the data), or "
             "feed it as is (the thin-plate network extrapolates)");
  }

  void DoConfigure() override {
    for (int i = 0; i < 6; ++i) {
      use_[i] = this->*FileMember(i) != "none";
      if (!use_[i]) continue;
      nets_[i] = Load(kModelParams[i], this->*FileMember(i));
      const auto& sc = nets_[i].scaling();
      for (int j = 0; j < 2; ++j) {
        lo_[2 * i + j] = outside_ == "clamp" ? sc.min[j] : -HUGE_VAL;
        hi_[2 * i + j] = outside_ == "clamp" ? sc.max[j] : HUGE_VAL;
      }
    }
  }

 protected:
  // The six networks at this sample's inputs. The host's step evaluates them once per sample
  // for the output and the update together (BacksteppingBlock::DoStep), so nothing is cached.
  void Estimate(const double* in, q::Vector6* h) const override {
    // The networks' inputs: position/angle and rate of each axis.
    double x[12];
    for (int i = 0; i < 3; ++i) {
      x[2 * i] = in[qc::kPos + i];
      x[2 * i + 1] = in[qc::kVel + i];
      x[6 + 2 * i] = in[qc::kAtt + i];
      x[7 + 2 * i] = in[qc::kRates + i];
    }
    for (int i = 0; i < 6; ++i) {
      if (!use_[i]) {
        (*h)[i] = 0.0;
        continue;
      }
      const Eigen::RowVector2d xi(qc::Clamp(x[2 * i], lo_[2 * i], hi_[2 * i]),
                                  qc::Clamp(x[2 * i + 1], lo_[2 * i + 1], hi_[2 * i + 1]));
      (*h)[i] = nets_[i].Predict(xi)[0];
    }
  }

 private:
  static constexpr const char* kDefaultDir = "models/rbf_backstepping/";
  static constexpr const char* kModelParams[6] = {"model_h_x",   "model_h_y",     "model_h_z",
                                                  "model_h_phi", "model_h_theta", "model_h_psi"};
  static constexpr const char* kFiles[6] = {"h_x.json",   "h_y.json",     "h_z.json",
                                            "h_phi.json", "h_theta.json", "h_psi.json"};
  static constexpr const char* kAxes[6] = {"h_x", "h_y", "h_z", "h_phi", "h_theta", "h_psi"};
  static constexpr const char* kInputs[6] = {"x, xd",     "y, yd",         "z, zd",
                                             "phi, phid", "theta, thetad", "psi, psid"};
  static std::string RbfBackstepping::*FileMember(int i) {
    static std::string RbfBackstepping::*const kMembers[6] = {
        &RbfBackstepping::file_hx_,   &RbfBackstepping::file_hy_,
        &RbfBackstepping::file_hz_,   &RbfBackstepping::file_hphi_,
        &RbfBackstepping::file_htheta_, &RbfBackstepping::file_hpsi_};
    return kMembers[i];
  }

  static cicada::numerics::RbfNetwork Load(const std::string& param, const std::string& path) {
    return cicada_models::LoadModelFile(param, path, 2, 1,
                                        "an uncertainty network needs 2 inputs (the axis' position or angle, then "
                                        "its rate) and 1 output");
  }

  std::string file_hx_, file_hy_, file_hz_, file_hphi_, file_htheta_, file_hpsi_;
  std::string outside_;
  std::array<cicada::numerics::RbfNetwork, 6> nets_;
  bool use_[6] = {};        // false: "none", h_i = 0
  double lo_[12], hi_[12];  // per network input: the clamp range (infinite for "extrapolate")
};

CICADA_PLUGIN("rbf_backstepping", RbfBackstepping)
