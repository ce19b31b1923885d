#pragma once
// The desired path of a scene (TrajectorySpec, scene/scene.h) as a controller::Trajectory, and the
// load-time checks that the path can be followed: every point under a barrier (inside the
// footprint of a barrier whose underside is at or above the path plane; the floor's if there is
// none) and reachable by the arm with the EPM above it (the EPM's offset from the capsule and its
// axis relative to the heading kept as at t = 0; controller::SolveEpmIk).
#include <memory>
#include <string>

#include "controller/kinematic_chain.h"
#include "controller/trajectory.h"
#include "scene/scene.h"

namespace capsim::sim {

// nullptr for Type::kNone or bad parameters (then *error is "<type>.<field>: <reason>").
std::unique_ptr<controller::Trajectory> MakeSceneTrajectory(const TrajectorySpec& spec,
                                                            std::string* error);

// Arc-length spacing of the path checks, m.
inline constexpr double kPathCheckSpacing = 0.005;

// "" when every checked path point lies in a barrier footprint, else a one-line reason naming it.
std::string CheckPathOnBarrier(const Scene& scene, const controller::Trajectory& trajectory);
// "" when every checked path point is reachable with the EPM above it, else a one-line reason.
std::string CheckPathReachable(const Scene& scene, const controller::KinematicChain& chain,
                               const controller::Trajectory& trajectory);

}  // namespace capsim::sim
