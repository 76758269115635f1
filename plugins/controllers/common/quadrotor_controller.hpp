// What the quadrotor trajectory-tracking controllers (pid_cascade, mpc_pid, backstepping,
// rbf_backstepping) have in common: the eight input ports each of them declares, in one order so
// any of them can be swapped into a flight config; the index of each port in the concatenated
// input vector; and the scalar helpers their laws and messages use. Only what is the same in all
// of them lives here; each law stays in its own plugin.
//
// Header only, no CMakeLists.txt in this folder (plugins/CMakeLists.txt adds every folder that
// has one). A plugin that includes it adds plugins/controllers to its include path:
//   target_include_directories(cicada_plugin_<name> PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <cicada/spec.hpp>

namespace cicada_quadrotor {

// Input layout: the ports of DeclareInputs concatenated in declaration order.
constexpr int kPosRef = 0, kVelRef = 3, kAccRef = 6, kYawRef = 9, kPos = 10, kAtt = 13, kVel = 16,
              kRates = 19, kNumInputs = 22;

// The eight inputs: the reference (position, its first and second derivatives, heading) from a
// trajectory, then the measured state of the quadrotor plant. rates_doc says whether and how the
// controller reads the Euler-angle rates, the one input the laws treat differently.
template <class T>
void DeclareInputs(cicada::Spec<T>& s, const std::string& rates_doc) {
  s.Input("position_ref", 3, "m").Doc("[x_ref, y_ref, z_ref], inertial frame, z up");
  s.Input("velocity_ref", 3, "m/s").Doc("d/dt of position_ref");
  s.Input("acceleration_ref", 3, "m/s^2").Doc("d2/dt2 of position_ref (feedforward)");
  s.Input("yaw_ref", 1, "rad").Doc("heading reference psi_ref");
  s.Input("position", 3, "m").Doc("measured [x, y, z], inertial frame, z up");
  s.Input("attitude", 3, "rad").Doc("measured Euler angles Z-Y-X [phi, theta, psi]");
  s.Input("velocity", 3, "m/s").Doc("measured [xd, yd, zd], inertial frame");
  s.Input("rates", 3, "rad/s").Doc("measured Euler-angle rates [phid, thetad, psid]; " + rates_doc);
}

// Marks an output as computed from this sample's inputs, all eight of them (feedthrough):
//   ReadsAllInputs(s.Output("U", 4, "N, N m")).Doc("...");
template <class PortRef>
PortRef ReadsAllInputs(PortRef port) {
  port.DependsOn({"position_ref", "velocity_ref", "acceleration_ref", "yaw_ref", "position",
                  "attitude", "velocity", "rates"});
  return port;
}

// A number as it reads in a message.
inline std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

inline double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

// Angle wrapped to [-pi, pi], so a yaw error never takes the long way round.
inline double Wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace cicada_quadrotor
