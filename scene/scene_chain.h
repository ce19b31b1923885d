#pragma once
// The arm of a loaded scene as a controller::KinematicChain: the URDF's joints with the scene's
// base pose (X_WA), EPM mount (X_TE), joint position limits (arm.joint_limits) and speed limit
// (arm.joint_speed_limit, if > 0, caps every joint's max_velocity). Reads the URDF again; throws
// SceneError if it no longer loads (it loaded when the scene was validated).
#include "controller/kinematic_chain.h"
#include "scene/scene.h"
#include "scene/scene_error.h"

namespace capsim::sim {

controller::KinematicChain LoadSceneChain(const Scene& scene);

}  // namespace capsim::sim
