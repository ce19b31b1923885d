// Scene section `arm`: the URDF (required), base pose, initial joints (required), EPM mount, joint
// speed limit and optional tighter joint limits. The URDF is read here once, through the chain
// loader (sim/chain_loader: six revolute joints up to the `epm` link, every mesh file present), so
// that q0 and the limits are checked against the arm actually described.
#include "controller/kinematic_chain.h"
#include "scene/urdf_chain_loader.h"
#include "scene/scene_sections.h"

namespace capsim::sim {

using scene_yaml::FormatNumber;
using scene_yaml::MapReader;
using scene_yaml::Range;

void ParseArmSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  MapReader r(src, node, "arm");
  ArmSpec& arm = scene->arm;
  const YAML::Node urdf_node = r.Require("urdf", "the path of the arm's URDF (relative to the scene)");
  arm.urdf = scene_yaml::ReadExistingFile(src, urdf_node, r.KeyPath("urdf"), "the arm's URDF");
  const YAML::Node base = r.Get("base");
  r.Get("epm_mount");  // read below, once the URDF's default mount is known
  const YAML::Node q0 = r.Require("q0", "the initial joint angles (rad), one per joint");
  const YAML::Node limits = r.Get("joint_limits");
  const YAML::Node speed = r.Get("joint_speed_limit");
  std::string on_contact = "stop";
  if (r.Read("on_contact", &on_contact) && on_contact != "stop" && on_contact != "report") {
    r.Fail("on_contact", "expected stop or report, got '" + on_contact + "'");
  }
  arm.stop_on_contact = on_contact == "stop";
  r.Finish();

  controller::KinematicChain chain;
  try {
    chain = LoadUrdfArm(arm.urdf).chain;
  } catch (const UrdfError& e) {
    // "<urdf>:<line>: <detail>": the scene's line for arm.urdf, then the URDF's own
    src.Fail(urdf_node, r.KeyPath("urdf"), e.what());
  }
  const int dof = chain.dof();

  if (base.IsDefined()) r.Read("base", &arm.base);
  // absent: the URDF's own mount, which puts Ez perpendicular to the flange axis
  if (!r.Read("epm_mount", &arm.epm_mount)) arm.epm_mount = PoseSpec::FromIsometry(chain.X_TE);

  double slowest = HUGE_VAL;
  for (const auto& joint : chain.joints) slowest = std::min(slowest, joint.max_velocity);
  if (speed.IsDefined()) {
    // 0 keeps the URDF's limits; an override can only slow the arm down
    r.Read("joint_speed_limit", &arm.joint_speed_limit, Range::Closed(0, slowest));
  }

  arm.joint_limits.clear();
  if (limits.IsDefined() && !limits.IsNull()) {
    const std::string path = r.KeyPath("joint_limits");
    if (!limits.IsSequence() || static_cast<int>(limits.size()) != dof) {
      src.Fail(limits, path, "expected a list of " + std::to_string(dof) +
                                 " [lower, upper] pairs (rad), one per joint, got " +
                                 (limits.IsSequence() ? std::to_string(limits.size()) + " entries"
                                                      : scene_yaml::Describe(limits)));
    }
    for (int j = 0; j < dof; ++j) {
      const std::string jpath = scene_yaml::Index(path, static_cast<std::size_t>(j));
      const YAML::Node pair = limits[static_cast<std::size_t>(j)];
      const Eigen::VectorXd lim = scene_yaml::ReadVector(src, pair, jpath, 2, Range::Any());
      const auto& joint = chain.joints[static_cast<std::size_t>(j)];
      if (!(lim[0] < lim[1])) {
        src.Fail(pair, jpath, "expected lower < upper, got [" + FormatNumber(lim[0]) + ", " +
                                  FormatNumber(lim[1]) + "]");
      }
      if (lim[0] < joint.lower || lim[1] > joint.upper) {
        src.Fail(pair, jpath, "expected limits within the URDF's [" + FormatNumber(joint.lower) +
                                  ", " + FormatNumber(joint.upper) + "] rad of joint '" +
                                  joint.name + "', got [" + FormatNumber(lim[0]) + ", " +
                                  FormatNumber(lim[1]) + "]");
      }
      arm.joint_limits.emplace_back(lim[0], lim[1]);
    }
  } else {
    for (const auto& joint : chain.joints) arm.joint_limits.emplace_back(joint.lower, joint.upper);
  }

  const std::string q0_path = r.KeyPath("q0");
  if (!q0.IsSequence() || static_cast<int>(q0.size()) != dof) {
    src.Fail(q0, q0_path, "expected a list of " + std::to_string(dof) + " joint angles (rad), one per joint of " +
                              arm.urdf + ", got " +
                              (q0.IsSequence() ? std::to_string(q0.size()) : scene_yaml::Describe(q0)));
  }
  arm.q0 = scene_yaml::ReadVector(src, q0, q0_path, dof, Range::Any());
  for (int j = 0; j < dof; ++j) {
    const Eigen::Vector2d& lim = arm.joint_limits[static_cast<std::size_t>(j)];
    if (arm.q0[j] < lim[0] || arm.q0[j] > lim[1]) {
      src.Fail(q0[static_cast<std::size_t>(j)], scene_yaml::Index(q0_path, static_cast<std::size_t>(j)),
               "expected an angle within the joint limits [" + FormatNumber(lim[0]) + ", " +
                   FormatNumber(lim[1]) + "] rad of '" +
                   chain.joints[static_cast<std::size_t>(j)].name + "', got " +
                   FormatNumber(arm.q0[j]));
    }
  }
}

}  // namespace capsim::sim
