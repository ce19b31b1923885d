// Scene trajectories and their load-time checks (see scene_trajectory.h).
#include "scene/scene_trajectory.h"

#include <cmath>
#include <cstdio>

#include "controller/inverse_kinematics.h"

namespace capsim::sim {
namespace {

std::string Point(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g) m", p.x(), p.y(), p.z());
  return buf;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Samples s = 0, spacing, ..., length (the end included).
template <typename F>
std::string ForEachPathPoint(const controller::Trajectory& trajectory, F f) {
  const double length = trajectory.length();
  const int count = static_cast<int>(std::ceil(length / kPathCheckSpacing));
  for (int i = 0; i <= count; ++i) {
    const double s = std::min(length, i * kPathCheckSpacing);
    const controller::TrajectorySample sample =
        trajectory.Sample(trajectory.start_time() + s / trajectory.speed());
    std::string why = f(s, sample);
    if (!why.empty()) return why;
  }
  return "";
}

bool InFootprint(const BarrierSpec& box, const Eigen::Vector3d& p) {
  const Eigen::Vector3d local = box.pose.ToIsometry().inverse() * p;
  return std::abs(local.x()) <= 0.5 * box.size.x() && std::abs(local.y()) <= 0.5 * box.size.y();
}

// Lowest world z of a box (its eight corners).
double Underside(const BarrierSpec& box) {
  const Eigen::Isometry3d X = box.pose.ToIsometry();
  double z = HUGE_VAL;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner(((c & 1) ? 0.5 : -0.5) * box.size.x(),
                                 ((c & 2) ? 0.5 : -0.5) * box.size.y(),
                                 ((c & 4) ? 0.5 : -0.5) * box.size.z());
    z = std::min(z, (X * corner).z());
  }
  return z;
}

}  // namespace

std::unique_ptr<controller::Trajectory> MakeSceneTrajectory(const TrajectorySpec& spec,
                                                            std::string* error) {
  switch (spec.type) {
    case TrajectorySpec::Type::kNone:
      if (error) *error = "trajectory.type: no trajectory";
      return nullptr;
    case TrajectorySpec::Type::kLine: {
      controller::LineParams p;
      p.start = spec.start;
      p.direction = spec.direction;
      p.length = spec.length;
      p.speed = spec.speed;
      p.start_time = spec.start_time;
      return controller::MakeLineTrajectory(p, error);
    }
    case TrajectorySpec::Type::kSine: {
      controller::SineParams p;
      p.start = spec.start;
      p.direction = spec.direction;
      p.amplitude = spec.amplitude;
      p.wavelength = spec.wavelength;
      p.along_track_length = spec.along_track_length;
      p.speed = spec.speed;
      p.start_time = spec.start_time;
      return controller::MakeSineTrajectory(p, error);
    }
    case TrajectorySpec::Type::kPolyline: {
      controller::PolylineParams p;
      p.waypoints = spec.waypoints;
      p.speed = spec.speed;
      p.start_time = spec.start_time;
      p.corner_blend = spec.corner_blend;
      return controller::MakePolylineTrajectory(p, error);
    }
  }
  return nullptr;
}

std::string CheckPathOnBarrier(const Scene& scene, const controller::Trajectory& trajectory) {
  const double path_z = trajectory.Sample(trajectory.start_time()).p_des.z();
  std::vector<const BarrierSpec*> supports;
  for (const BarrierSpec& b : scene.barriers) {
    // a footprint is a box's: a path along a lumen or past a post of another shape is the
    // scene's to get right (the run reports where the capsule went)
    if (b.shape != BarrierSpec::Shape::kBox) return "";
  }
  for (const BarrierSpec& b : scene.barriers) {
    // a barrier the capsule can be pressed against from below (1 mm of slack for rounding)
    if (Underside(b) >= path_z - 1e-3) supports.push_back(&b);
  }
  if (supports.empty()) supports.push_back(&scene.floor);
  return ForEachPathPoint(trajectory, [&](double s, const controller::TrajectorySample& sample) {
    for (const BarrierSpec* b : supports) {
      if (InFootprint(*b, sample.p_des)) return std::string();
    }
    std::string names;
    for (const BarrierSpec* b : supports) names += (names.empty() ? "" : ", ") + b->name;
    return "the path leaves the barrier: the point " + Point(sample.p_des) + " at s = " + Num(s) +
           " m lies outside the footprint of " + names;
  });
}

std::string CheckPathReachable(const Scene& scene, const controller::KinematicChain& chain,
                               const controller::Trajectory& trajectory) {
  // the EPM pose relative to the capsule at t = 0, carried along the path
  const Eigen::Isometry3d X_WE0 = controller::CalcEpmPose(chain, scene.arm.q0);
  const Eigen::Isometry3d X_WC0 = scene.capsule.initial.ToIsometry();
  const Eigen::Vector3d p_WCm0 = X_WC0 * scene.capsule.magnet_offset;
  const double height = X_WE0.translation().z() - p_WCm0.z();
  const Eigen::Vector3d h0 = X_WC0.linear().col(2);
  const double yaw0 = std::atan2(h0.y(), h0.x());
  Eigen::VectorXd seed = scene.arm.q0;
  return ForEachPathPoint(trajectory, [&](double s, const controller::TrajectorySample& sample) {
    const double yaw = std::atan2(sample.h_des.y(), sample.h_des.x());
    controller::EpmTarget target;
    target.p_WEo = sample.p_des + Eigen::Vector3d(0, 0, height);
    target.ez_W = Eigen::AngleAxisd(yaw - yaw0, Eigen::Vector3d::UnitZ()) * X_WE0.linear().col(2);
    const controller::IkResult ik = controller::SolveEpmIk(chain, target, seed);
    if (ik.status != controller::IkStatus::kConverged) {
      return "unreachable path: the point " + Point(sample.p_des) + " at s = " + Num(s) +
             " m needs the EPM at " + Point(target.p_WEo) +
             ", outside the arm's workspace within its joint limits (" + ik.message + ")";
    }
    seed = ik.q;
    return std::string();
  });
}

}  // namespace capsim::sim
