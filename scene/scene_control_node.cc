// The scene's controller side (see scene_control_node.h).
#include "scene/scene_control_node.h"

#include <string>
#include <utility>

#include "magnetics/cylinder_field.h"
#include "scene/scene_error.h"
#include "scene/scene_trajectory.h"

namespace capsim::sim {

controller::CapsuleEstimatorParams MakeSceneEstimatorParams(const Scene& scene) {
  const SensorsSpec& s = scene.localization.sensors;
  controller::CapsuleEstimatorParams p;
  p.epm = scene.epm;
  p.p_CCm_C = scene.capsule.magnet_offset;
  for (int k = 0; k < controller::kHallTriplets; ++k) {
    controller::HallMount& h = p.hall[k];
    h.p_CH_C = s.hall.triplet[k].position;
    h.R_CH = PoseSpec{Eigen::Vector3d::Zero(), s.hall.triplet[k].rpy}.ToIsometry().linear();
    // the capsule magnet is magnetized along Cz, centred at p_CCm_C
    h.B_residual_H = h.R_CH.transpose() *
                     magnetics::CalcCylinderField(scene.capsule.magnet, h.p_CH_C - p.p_CCm_C);
  }
  p.R_CI = PoseSpec{Eigen::Vector3d::Zero(), s.imu.rpy}.ToIsometry().linear();
  p.method = s.method == "field-map" ? controller::LocalizationMethod::kFieldMap
                                     : controller::LocalizationMethod::kDipoleInversion;
  p.map_grid = {s.map_extent, s.map_extent, s.map_step};
  p.localization.min_field = s.min_field;
  p.localization.sensor_range = s.hall.range;
  p.localization.field_noise = s.field_noise >= 0 ? s.field_noise : s.hall.noise;
  // per-triplet azimuth flag only matters for the start of the joint solve: be lenient
  p.localization.max_azimuth_error = 0.05;
  p.localization.max_relative_residual = 0.05;
  p.filter.k_p = s.k_p;
  p.filter.k_i = s.k_i;
  p.filter.heading_gain = s.heading_gain;
  p.filter.accel_gate = s.accel_gate;
  p.filter.gravity = scene.physics.gravity.norm() > 0 ? scene.physics.gravity.norm() : 9.81;
  p.mid_plane_width = s.mid_plane_width;
  p.max_position_std = s.max_position_std;
  p.max_yaw_std = s.max_yaw_std;
  p.max_relative_residual = s.max_relative_residual;
  p.side_W = scene.physics.gravity.norm() > 0 ? Eigen::Vector3d(scene.physics.gravity.normalized())
                                              : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
  return p;
}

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
  std::unique_ptr<controller::ControlNode> node;
  if (scene.localization.mode == "sensors") {
    node = std::make_unique<controller::ControlNode>(scene.control.params, chain, magnets,
                                                     std::move(trajectory),
                                                     MakeSceneEstimatorParams(scene));
  } else {
    node = std::make_unique<controller::ControlNode>(scene.control.params, chain, magnets,
                                                     std::move(trajectory));
  }
  if (!node->ok()) throw SceneError(scene.file + ": " + node->error());
  return node;
}

}  // namespace capsim::sim
