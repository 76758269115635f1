// Backstepping trajectory-tracking controller for the quadrotor, designed on the core reduced
// model (CRM, thesis eqs. 73-75 with ERRATA Q8/Q14): thesis section 5.1.2, eqs. (80)-(97), with
// the laws of eq. (97) corrected per ERRATA B1 (+k_{2i} z_{2i}), B2 (h_theta in U3) and B3 (h is
// an acceleration), and U2, U3 torque-valued (Q8). Desired roll and pitch come from the virtual
// controls Ux, Uy by eq. (83). The laws as implemented and every choice: docs/backstepping.md.
//
// The law itself is cicada::numerics::backstepping::Law (core/numerics, backstepping_law.hpp);
// the ports, parameters and the sample-by-sample driving are BacksteppingBlock
// (backstepping_block.hpp), shared with the RBF-augmented variant `rbf_backstepping`
// (plugins/controllers/rbf_backstepping/), which estimates h instead of taking it as zero. This
// component is the "standard backstepping" of Tables 9 and 10: h = 0.
#include <cicada/plugin.hpp>

#include "backstepping_block.hpp"

class Backstepping : public cicada_backstepping::BacksteppingBlock {
 public:
  static constexpr const char* kName = "backstepping";

  static void Declare(cicada::Spec<Backstepping>& s) {
    s.Summary(
        "Backstepping on the quadrotor CRM (thesis 5.1.2, eqs. 80-97 corrected per ERRATA B1-B3, "
        "Q8, Q14): position -> Ux, Uy -> desired roll/pitch (eq. 83); altitude -> U1; "
        "attitude/heading -> torques U2..U4. Discrete, zero-order hold");
    s.Version("1.0.0");
    DeclareLaw(s);
  }
};

CICADA_PLUGIN("backstepping", Backstepping)
