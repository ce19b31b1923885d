#pragma once
// The scene's controller side: controller::ControlNode built from a scene's control parameters,
// magnets, trajectory and (mode sensors) the capsule estimator's parameters. Bullet-free, so that
// the simulator and the hardware program (capsim-control) build the very same node from the same
// scene file.
#include <memory>

#include "controller/capsule_estimator.h"
#include "controller/control_node.h"
#include "controller/kinematic_chain.h"
#include "scene/scene.h"

namespace capsim::sim {

// Throws SceneError naming the field the controller (or the estimator) rejects.
std::unique_ptr<controller::ControlNode> MakeSceneControlNode(const Scene& scene,
                                                              const controller::KinematicChain& chain);

// The estimator of localization.sensors: triplet mounts and the capsule magnet's own field at each
// (exact cylinder model: the calibration the capsule would get at assembly), IMU axes, method,
// noise model, filter gains. Does not validate (ControlNode does).
controller::CapsuleEstimatorParams MakeSceneEstimatorParams(const Scene& scene);

}  // namespace capsim::sim
