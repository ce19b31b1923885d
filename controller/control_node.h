#pragma once
// The controller side of one control tick, exactly as both the simulator (sim/closed_loop.cc) and
// the hardware program (capsim-control) run it, so that the code tested in simulation is the code
// that drives the arm: a capsule pose measurement and the measured joint angles in, joint targets
// out, with the desired pose sampled from the trajectory at the tick's time.
//
// Pose sources: the truth-noise mode hands in a pose measurement directly (StepWithPose); the
// sensors mode turns a SensorFrame into one through the estimator first
// (controller/capsule_estimator.h), with the EPM pose from forward kinematics of q_meas. When the
// estimate is not ok (weak field, saturated triplet, NaN sample, singular plane, no match) the
// node holds the arm: the loop gets no pose, keeps q_cmd and reports kInvalidInput with the
// estimator's message; estimate() tells the estimator's own status.
// Construction validates; the steps never throw and never allocate.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "controller/capsule_estimator.h"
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
  // Also able to run the sensors mode: the estimator is built from `estimator` (its epm is
  // replaced by magnets.epm); ok() is false when its parameters are invalid.
  ControlNode(const ControlParams& params, const KinematicChain& chain,
              const magnetics::MagnetPair& magnets, std::unique_ptr<Trajectory> trajectory,
              const CapsuleEstimatorParams& estimator);

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  double dt() const { return loop_.dt(); }
  int dof() const { return loop_.dof(); }
  const Trajectory& trajectory() const { return *trajectory_; }

  // One tick with a pose measurement (time in pose.time). The reference stays valid until the
  // next step.
  const ControlOutput& StepWithPose(const PoseMeasurement& pose, const Eigen::VectorXd& q_meas);

  // One tick with whatever the capsule side delivered. kSensors without an estimator holds with
  // kInvalidInput.
  const ControlOutput& Step(const CapsuleMessage& message, const Eigen::VectorXd& q_meas);

  // The desired pose of the last step.
  const TrajectorySample& desired() const { return desired_; }
  // The estimator's output of the last kSensors step; nullptr without an estimator.
  const CapsuleEstimate* estimate() const { return estimator_ ? &estimator_->last() : nullptr; }
  const CapsuleEstimator* estimator() const { return estimator_.get(); }

 private:
  const ControlOutput& HoldWith(double time, const Eigen::VectorXd& q_meas, const char* message);

  KinematicChain chain_;
  std::unique_ptr<CapsuleEstimator> estimator_;
  Eigen::MatrixXd J_R_;   // scratch for the EPM pose (sized at construction)
  ControlOutput held_;
  std::unique_ptr<Trajectory> trajectory_;
  ControlLoop loop_;
  std::string error_;
  TrajectorySample desired_;
};

}  // namespace capsim::controller
