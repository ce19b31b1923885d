#pragma once
// The scene's controller side: controller::ControlNode built from a scene's control parameters,
// magnets and trajectory. Bullet-free, so that the simulator and the hardware program
// (capsim-control) build the very same node from the same scene file.
#include <memory>

#include "controller/control_node.h"
#include "controller/kinematic_chain.h"
#include "sim/scene.h"

namespace capsim::sim {

// Throws SceneError naming the field the controller rejects.
std::unique_ptr<controller::ControlNode> MakeSceneControlNode(const Scene& scene,
                                                              const controller::KinematicChain& chain);

}  // namespace capsim::sim
