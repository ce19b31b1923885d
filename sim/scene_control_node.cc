// The scene's controller side (see scene_control_node.h).
#include "sim/scene_control_node.h"

#include <string>
#include <utility>

#include "sim/scene_error.h"
#include "sim/scene_trajectory.h"

namespace capsim::sim {

std::unique_ptr<controller::ControlNode> MakeSceneControlNode(const Scene& scene,
                                                              const controller::KinematicChain& chain) {
  std::string why;
  std::unique_ptr<controller::Trajectory> trajectory = MakeSceneTrajectory(scene.trajectory, &why);
  if (!trajectory) throw SceneError(scene.file + ": " + why);
  magnetics::MagnetPair magnets;
  magnets.epm = scene.epm;
  magnets.capsule = scene.capsule.magnet;
  magnets.exact_axial_nodes = scene.magnetics.exact_axial_nodes;
  magnets.exact_azimuthal_nodes = scene.magnetics.exact_azimuthal_nodes;
  auto node = std::make_unique<controller::ControlNode>(scene.control.params, chain, magnets,
                                                        std::move(trajectory));
  if (!node->ok()) throw SceneError(scene.file + ": " + node->error());
  return node;
}

}  // namespace capsim::sim
