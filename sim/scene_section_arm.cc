// Scene section `arm`: the URDF (required), base pose, initial joints (required), EPM mount, joint
// speed limit and optional tighter joint limits. The URDF is read here once, through the chain
// loader, so that q0 and the limits are checked against the arm actually described, and every mesh
// it names is checked to exist (mesh paths are relative to the URDF file).
#include <filesystem>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "controller/kinematic_chain.h"
#include "sim/scene_sections.h"
#if __has_include("sim/chain_loader/urdf_chain_loader.h")
#include "sim/chain_loader/urdf_chain_loader.h"
#define CAPSIM_HAVE_CHAIN_LOADER 1
#endif

namespace capsim::sim {
namespace {

using scene_yaml::FormatNumber;
using scene_yaml::MapReader;
using scene_yaml::Range;

// Empty when every mesh of the URDF exists, else a one-line reason.
std::string CheckUrdfMeshes(const std::string& urdf_path) {
  namespace fs = std::filesystem;
  // urdfdom reports through console_bridge on stderr; our own message is the one line
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model) return "not a valid URDF";
  const fs::path dir = fs::path(urdf_path).parent_path();
  auto check = [&](const urdf::GeometrySharedPtr& geometry, const std::string& where) {
    if (!geometry || geometry->type != urdf::Geometry::MESH) return std::string();
    const auto* mesh = static_cast<const urdf::Mesh*>(geometry.get());
    std::string name = mesh->filename;
    if (name.rfind("file://", 0) == 0) name = name.substr(7);
    if (name.find("://") != std::string::npos) {
      return "mesh '" + mesh->filename + "' of " + where +
             ": expected a file path (relative to the URDF), not a URI";
    }
    fs::path p(name);
    if (p.is_relative()) p = dir / p;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      return "mesh not found: " + p.lexically_normal().string() + " (" + where + ")";
    }
    return std::string();
  };
  for (const auto& [name, link] : model->links_) {
    for (const auto& visual : link->visual_array) {
      if (std::string e = check(visual->geometry, "link '" + name + "' visual"); !e.empty()) return e;
    }
    for (const auto& collision : link->collision_array) {
      if (std::string e = check(collision->geometry, "link '" + name + "' collision"); !e.empty()) {
        return e;
      }
    }
  }
  return "";
}

}  // namespace

void ParseArmSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  MapReader r(src, node, "arm");
  ArmSpec& arm = scene->arm;
  const YAML::Node urdf_node = r.Require("urdf", "the path of the arm's URDF (relative to the scene)");
  arm.urdf = scene_yaml::ReadExistingFile(src, urdf_node, r.KeyPath("urdf"), "the arm's URDF");
  const YAML::Node base = r.Get("base");
  const YAML::Node mount = r.Get("epm_mount");
  const YAML::Node q0 = r.Require("q0", "the initial joint angles (rad), one per joint");
  const YAML::Node limits = r.Get("joint_limits");
  const YAML::Node speed = r.Get("joint_speed_limit");
  r.Finish();

  controller::KinematicChain chain;
  std::string error;
#ifdef CAPSIM_HAVE_CHAIN_LOADER
  if (!LoadUrdfChain(arm.urdf, &chain, &error)) src.Fail(urdf_node, r.KeyPath("urdf"), arm.urdf + ": " + error);
#else
  src.Fail(urdf_node, r.KeyPath("urdf"), "the URDF chain loader is not built yet");
#endif
  if (std::string e = CheckUrdfMeshes(arm.urdf); !e.empty()) {
    src.Fail(urdf_node, r.KeyPath("urdf"), arm.urdf + ": " + e);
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
