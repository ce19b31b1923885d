// Scene arm -> KinematicChain (see scene_chain.h).
#include "scene/scene_chain.h"

#include <algorithm>
#include <string>

#include "scene/urdf_chain_loader.h"

namespace capsim::sim {

controller::KinematicChain LoadSceneChain(const Scene& scene) {
  controller::KinematicChain chain;
  std::string error;
  if (!LoadUrdfChain(scene.arm.urdf, &chain, &error)) {
    throw SceneError(scene.file + ": arm.urdf: " + scene.arm.urdf + ": " + error);
  }
  if (chain.joints.size() != scene.arm.joint_limits.size() || chain.dof() != scene.arm.q0.size()) {
    throw SceneError(scene.file + ": arm.urdf: " + scene.arm.urdf +
                     " changed since the scene was loaded (joint count)");
  }
  chain.X_WA = scene.arm.base.ToIsometry();
  chain.X_TE = scene.arm.epm_mount.ToIsometry();
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    chain.joints[i].lower = scene.arm.joint_limits[i][0];
    chain.joints[i].upper = scene.arm.joint_limits[i][1];
    if (scene.arm.joint_speed_limit > 0) {
      chain.joints[i].max_velocity =
          std::min(chain.joints[i].max_velocity, scene.arm.joint_speed_limit);
    }
  }
  return chain;
}

}  // namespace capsim::sim
