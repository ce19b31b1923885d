#pragma once
// Inverse kinematics of the EPM centre frame E: joint angles within the limits that put the magnet
// centre at p_WEo and its magnetization Ez along a direction (5-DoF: the roll about Ez is free, as
// the axially symmetric magnet's field does not depend on it), or E at a full pose (6-DoF). Damped
// least squares with Levenberg-Marquardt damping control and joint limits as bounds; optional
// deterministic restarts from spread seeds. For open-loop scripts and scene checks, not the
// per-tick controller path (it allocates). Never throws; the result says whether and how well it
// converged.
#include <Eigen/Geometry>
#include <string>

#include "controller/kinematic_chain.h"

namespace capsim::controller {

struct EpmTarget {
  Eigen::Vector3d p_WEo = Eigen::Vector3d::Zero();  // EPM centre in world, m
  Eigen::Vector3d ez_W =
      Eigen::Vector3d::UnitZ();  // magnetization direction in world (normalized here)
  bool full_pose = false;        // true: also fix the roll, R_WE below
  Eigen::Matrix3d R_WE =
      Eigen::Matrix3d::Identity();  // full orientation (full_pose only; its z wins over ez_W)
};

struct IkOptions {
  int max_iterations = 300;          // total Levenberg-Marquardt trials per start, >= 1
  double position_tolerance = 1e-9;  // |p_WEo - target|, m, > 0
  double angle_tolerance = 1e-9;  // angle between Ez and the target axis (or of R error), rad, > 0
  double orientation_length =
      0.1;                        // m per rad: weight of angle errors against position errors, > 0
  double initial_damping = 1e-2;  // lambda at start, m (units of J's linear part), > 0
  double max_step = 0.5;          // largest joint change per iteration, rad, > 0
  // Extra starts from seeds spread over the joint box (Halton), used only when a start fails, >= 0.
  // One start from a random seed to a random reachable target converges ~65% of the time on the
  // RV-6SDL (~93% without joint limits: the limits make the local minima); 32 restarts made all of
  // 1000 such 5-DoF targets converge (tests/controller/kinematics_test.cc).
  int restarts = 32;
};

enum class IkStatus {
  kConverged,      // both errors within the tolerances
  kMaxIterations,  // still improving when the iterations ran out
  kStalled,        // no further progress: a local minimum (joint limits) or an unreachable target
  kInvalidInput,  // bad seed size, non-finite target, zero axis, bad options, empty chain or limits
};

struct IkResult {
  IkStatus status = IkStatus::kInvalidInput;
  Eigen::VectorXd q;          // best joint angles found, within the limits, rad
  int iterations = 0;         // Levenberg-Marquardt trials over all starts
  int starts = 0;             // starts used (1 + restarts used)
  double position_error = 0;  // m, at q
  double angle_error = 0;     // rad, at q
  std::string message;        // one line, empty when converged
};

// Empty string when usable, else the first bad field and what was expected.
std::string ValidateIkOptions(const IkOptions& options);

// q_seed: n joint angles (rad), clamped into the limits before starting.
IkResult SolveEpmIk(const KinematicChain& chain, const EpmTarget& target,
                    const Eigen::VectorXd& q_seed, const IkOptions& options = IkOptions());

const char* ToString(IkStatus status);

}  // namespace capsim::controller
