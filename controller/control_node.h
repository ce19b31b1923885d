#pragma once
// The controller side of one control tick, exactly as both the simulator (sim/closed_loop.cc) and
// the hardware program (capsim-control) run it, so that the code tested in simulation is the code
// that drives the arm: a capsule pose measurement and the measured joint angles in, joint targets
// out, with the desired pose sampled from the trajectory at the tick's time.
//
// Pose sources: the truth-noise mode hands in a pose measurement directly (StepWithPose); the
// sensors mode (the localization issue) turns a SensorFrame into one through the estimator first.
// Construction validates; the steps never throw and never allocate.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "controller/control_loop.h"
#include "controller/sensor_frame.h"
#include "controller/trajectory.h"
#include "magnetics/wrench.h"

namespace capsim::controller {

// What the capsule side delivers each tick: a pose measurement (truth-noise mode: the simulator's
// true pose plus noise) or a raw sensor frame (sensors mode). Exactly one of the two is used.
struct CapsuleMessage {
  enum class Kind { kPose, kSensors };
  Kind kind = Kind::kPose;
  PoseMeasurement pose;   // kPose; pose.time is the tick's time
  SensorFrame sensors;    // kSensors; sensors.time is the tick's time
  double time() const { return kind == Kind::kPose ? pose.time : sensors.time; }
};

class ControlNode {
 public:
  // Takes ownership of the trajectory; ok() is false (and every step holds) when the loop's
  // parameters are invalid or the trajectory is missing.
  ControlNode(const ControlParams& params, const KinematicChain& chain,
              const magnetics::MagnetPair& magnets, std::unique_ptr<Trajectory> trajectory);

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  double dt() const { return loop_.dt(); }
  int dof() const { return loop_.dof(); }
  const Trajectory& trajectory() const { return *trajectory_; }

  // One tick with a pose measurement (time in pose.time). The reference stays valid until the
  // next step.
  const ControlOutput& StepWithPose(const PoseMeasurement& pose, const Eigen::VectorXd& q_meas);

  // One tick with whatever the capsule side delivered. kSensors needs the estimator of the
  // localization issue; until then it holds with kInvalidInput.
  const ControlOutput& Step(const CapsuleMessage& message, const Eigen::VectorXd& q_meas);

  // The desired pose of the last step.
  const TrajectorySample& desired() const { return desired_; }

 private:
  std::unique_ptr<Trajectory> trajectory_;
  ControlLoop loop_;
  std::string error_;
  TrajectorySample desired_;
};

}  // namespace capsim::controller
