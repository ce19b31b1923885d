#include "sim/scene_validation.h"

#include <memory>
#include <string>

#include "scene/scene_chain.h"
#include "scene/scene_control_node.h"
#include "scene/scene_error.h"
#include "scene/scene_trajectory.h"
#include "sim/capsule_sensors.h"

namespace capsim::sim {

void ValidateRunnable(const Scene& scene, const ArmModel* arm) {
  const World world(scene, arm);
  if (scene.trajectory.type == TrajectorySpec::Type::kNone) return;
  if (!arm) throw SceneError(scene.file + ": trajectory: a closed loop needs an arm");
  std::string why;
  if (!MakeSceneTrajectory(scene.trajectory, &why)) throw SceneError(scene.file + ": " + why);
  MakeSceneControlNode(scene, arm->chain);
  if (scene.localization.mode == "sensors") CapsuleSensors(scene, scene.run.seed);
}

void ValidateRunnable(const Scene& scene) {
  if (scene.arm.urdf.empty()) return ValidateRunnable(scene, nullptr);
  ArmModel arm;
  arm.chain = LoadSceneChain(scene);
  ValidateRunnable(scene, &arm);
}

}  // namespace capsim::sim
