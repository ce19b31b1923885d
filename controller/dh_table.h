#pragma once
// Standard Denavit-Hartenberg tables as data, and the KinematicChain with the same kinematics.
// The RV-6SDL's table is docs/robot.md's (from the Robotics Library's mitsubishi-rv6sl model).
// Used as the independent reference of the URDF (tests/scene/chain_loader_test.cc) and to build the
// arm without a URDF (tests/controller/).
//
// Convention (standard DH): X_{F(i-1) Fi} = Rz(theta_offset_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i),
// F0 = the arm base A, Fn = the tool flange T.
#include <Eigen/Geometry>
#include <vector>

#include "controller/kinematic_chain.h"

namespace capsim::controller {

struct DhRow {
  double d;             // offset along z_{i-1}, m
  double theta_offset;  // joint angle at q_i = 0, rad
  double a;             // length along x_i, m
  double alpha;         // twist about x_i, rad
  double lower;         // limit on q_i, rad
  double upper;         // limit on q_i, rad
  double max_velocity;  // speed limit, rad/s (> 0)
};

// Mitsubishi RV-6SDL, docs/robot.md (degrees there, radians here).
std::vector<DhRow> Rv6sdlDhTable();

// X_{F(i-1) Fi} at joint angle q (rad).
Eigen::Isometry3d CalcDhTransform(const DhRow& row, double q);

// X_AFi for i = 1..n by the plain DH product (index i-1); the last is the flange X_AT.
// q.size() must equal rows.size() (abort otherwise: a caller bug).
std::vector<Eigen::Isometry3d> CalcDhFramePoses(const std::vector<DhRow>& rows,
                                                const Eigen::VectorXd& q);

// A chain with exactly the DH kinematics, regrouped so that every joint turns about its own z:
//   joint 1: X_PJ = Rz(off_1);  joint i > 1: X_PJ = Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1})
//   Rz(off_i); X_LnT = Tz(d_n) Tx(a_n) Rx(alpha_n).
// Link i's frame is then DH frame i-1 turned by q_i + off_i about z_{i-1} (the URDF's link frames,
// scripts/make_urdf.py), and X_AT = X_AFn. Joint names joint1..jointn; X_WA = identity.
KinematicChain MakeChainFromDh(const std::vector<DhRow>& rows,
                               const Eigen::Isometry3d& X_TE = Eigen::Isometry3d::Identity());

// Default EPM mount of urdf/rv6sdl.urdf (joint epm_mount): centre 0.085 m out along the flange axis
// Tz, Ez = Tx (perpendicular to the flange axis): X_TE = Tz(0.085) Ry(+90 deg).
Eigen::Isometry3d DefaultEpmMount();

}  // namespace capsim::controller
