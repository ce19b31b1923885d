// DH tables as data; see dh_table.h for the regrouping that turns a DH table into a KinematicChain:
//   prod_i Rz(off_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)
//     = Rz(off_1) Rz(q_1) [Tz(d_1) Tx(a_1) Rx(alpha_1) Rz(off_2)] Rz(q_2) ... Rz(q_n) [Tz(d_n)
//     Tx(a_n) Rx(alpha_n)],
// since Rz(off + q) = Rz(off) Rz(q).
#include "controller/dh_table.h"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "magnetics/cylinder_magnet.h"

namespace capsim::controller {
namespace {

constexpr double kDeg = magnetics::kPi / 180.0;  // rad per degree

// Tz(d) Tx(a) Rx(alpha) Rz(theta): the fixed part of one regrouped step.
Eigen::Isometry3d FixedPart(double d, double a, double alpha, double theta) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(a, 0, d);
  X.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  X.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  return X;
}

}  // namespace

std::vector<DhRow> Rv6sdlDhTable() {
  // d (m), theta offset, a (m), alpha, min, max (deg), max speed (deg/s): docs/robot.md
  const double rows[6][7] = {
      {0.350, 0, 0.085, -90, -170, 170, 250}, {0, -90, 0.380, 0, -92, 135, 267},
      {0, -90, 0.100, -90, -129, 166, 267},   {0.425, 0, 0, 90, -160, 160, 352},
      {0, 180, 0, 90, -120, 120, 450},        {0.085, 0, 0, 0, -360, 360, 660},
  };
  std::vector<DhRow> table;
  for (const auto& r : rows) {
    table.push_back(
        DhRow{r[0], r[1] * kDeg, r[2], r[3] * kDeg, r[4] * kDeg, r[5] * kDeg, r[6] * kDeg});
  }
  return table;
}

Eigen::Isometry3d CalcDhTransform(const DhRow& row, double q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.rotate(Eigen::AngleAxisd(row.theta_offset + q, Eigen::Vector3d::UnitZ()));
  X.translate(Eigen::Vector3d(row.a, 0, row.d));  // Tz(d) Tx(a) in the turned frame
  X.rotate(Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()));
  return X;
}

std::vector<Eigen::Isometry3d> CalcDhFramePoses(const std::vector<DhRow>& rows,
                                                const Eigen::VectorXd& q) {
  if (static_cast<size_t>(q.size()) != rows.size()) {
    std::fprintf(stderr, "capsim: CalcDhFramePoses: q has %d entries, the table has %d rows\n",
                 static_cast<int>(q.size()), static_cast<int>(rows.size()));
    std::abort();
  }
  std::vector<Eigen::Isometry3d> X_AF(rows.size());
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (size_t i = 0; i < rows.size(); ++i) {
    X = X * CalcDhTransform(rows[i], q[i]);
    X_AF[i] = X;
  }
  return X_AF;
}

KinematicChain MakeChainFromDh(const std::vector<DhRow>& rows, const Eigen::Isometry3d& X_TE) {
  KinematicChain chain;
  for (size_t i = 0; i < rows.size(); ++i) {
    RevoluteJoint joint;
    joint.name = "joint" + std::to_string(i + 1);
    joint.X_PJ =
        i == 0 ? FixedPart(0, 0, 0, rows[0].theta_offset)
               : FixedPart(rows[i - 1].d, rows[i - 1].a, rows[i - 1].alpha, rows[i].theta_offset);
    joint.axis_J = Eigen::Vector3d::UnitZ();
    joint.lower = rows[i].lower;
    joint.upper = rows[i].upper;
    joint.max_velocity = rows[i].max_velocity;
    chain.joints.push_back(joint);
  }
  if (!rows.empty()) chain.X_LnT = FixedPart(rows.back().d, rows.back().a, rows.back().alpha, 0);
  chain.X_TE = X_TE;
  return chain;
}

Eigen::Isometry3d DefaultEpmMount() {
  Eigen::Isometry3d X_TE = Eigen::Isometry3d::Identity();
  X_TE.translation() = Eigen::Vector3d(0, 0, 0.085);
  X_TE.rotate(Eigen::AngleAxisd(90 * kDeg, Eigen::Vector3d::UnitY()));
  return X_TE;
}

}  // namespace capsim::controller
