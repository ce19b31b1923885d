#pragma once
// URDF -> controller::KinematicChain, plus what the physics world and the renderer need of the
// links (meshes, inertias). urdfdom only (no Bullet, no assimp), so the hardware build can load the
// same URDF. Throws UrdfError on bad input; the messages are one line naming the file, the line of
// the element when known, the element and what was expected, e.g.
//   urdf/bad.urdf:41: joint 'joint3' <limit>: expected lower <= upper (rad), got lower 1.5 >
//   upper 1.2
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/input_error.h"
#include "controller/kinematic_chain.h"

namespace capsim::sim {

// what() = "<file>[:<line>]: <detail>"; the parts are kept for callers that name the file
// themselves.
class UrdfError : public capsim::InputError {
 public:
  UrdfError(std::string file, int line, std::string detail);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based line of the offending element, 0 if unknown
  const std::string& detail() const { return detail_; }

 private:
  std::string file_;
  int line_;
  std::string detail_;
};

// One <visual> or <collision> shape of a link.
struct UrdfGeometry {
  enum class Kind { kMesh, kBox, kCylinder, kSphere };
  Kind kind = Kind::kMesh;
  std::string mesh;  // absolute path (kMesh), resolved relative to the URDF
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();         // mesh units -> m per axis (kMesh), > 0
  Eigen::Vector3d size = Eigen::Vector3d::Zero();          // full extents, m (kBox)
  double radius = 0;                                       // m (kCylinder, kSphere)
  double length = 0;                                       // m, along the geometry's z (kCylinder)
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();  // geometry frame G in the link frame L
  Eigen::Vector4d rgba{0.8, 0.8, 0.8, 1.0};  // visual colour, 0..1 (material color, if any)
};

// A URDF link on the chain, rigidly fixed to one chain frame M (its "mount"):
//   kBody:   M = the arm base A (body = -1) or the child link of chain.joints[body];
//   kFlange: M = the tool flange T (on the last body);
//   kEpm:    M = the EPM centre frame E (the tip link is E itself).
// So X_WL = X_WM * X_ML, and a scene that replaces chain.X_TE (the EPM mount) moves the EPM link.
struct UrdfLink {
  enum class Mount { kBody, kFlange, kEpm };
  std::string name;
  Mount mount = Mount::kBody;
  int body = -1;                                           // kBody: -1 = base, i = child of joint i
  Eigen::Isometry3d X_ML = Eigen::Isometry3d::Identity();  // link frame L in its mount frame M
  bool has_inertial = false;                               // false: the URDF gives no <inertial>
  double mass = 0;                                         // kg, > 0 when has_inertial
  Eigen::Isometry3d X_LCcm = Eigen::Isometry3d::Identity();  // COM frame (inertia axes) in L, m
  Eigen::Matrix3d I_Ccm = Eigen::Matrix3d::Zero();           // inertia about the COM in Ccm, kg m^2
  std::vector<UrdfGeometry> visuals;
  std::vector<UrdfGeometry> collisions;
};

struct UrdfArm {
  std::string file;                        // the URDF as given to the loader
  controller::KinematicChain chain;        // X_WA = identity (the base pose is the scene's)
  std::vector<UrdfLink> links;             // the links from the root to the tip, in that order
  std::vector<std::string> ignored_links;  // links not on the root-tip path (not loaded)
};

struct UrdfLoadOptions {
  std::string tip_link = "epm";  // the chain ends here; its frame is E
  std::string flange_joint =
      "flange";                  // fixed joint whose child is the flange T; empty: T = last link
  int revolute_joints = 6;       // expected revolute joints from the root to the tip; < 0: any >= 1
  bool check_mesh_files = true;  // a mesh file that does not exist is an error
};

// Loads `path`. Revolute joints become chain.joints (axis normalized; limits and <limit velocity>
// as the speed limit); fixed joints are folded into the next joint's X_PJ, or into X_LnT (up to and
// including `flange_joint`) and X_TE (after it, up to the tip). Throws UrdfError.
UrdfArm LoadUrdfArm(const std::string& path, const UrdfLoadOptions& options = UrdfLoadOptions());

// Status form for callers that do not catch: true and *chain on success; false and *error =
// "[line N: ]<detail>" (without the file name, which the caller adds) on bad input.
bool LoadUrdfChain(const std::string& path, controller::KinematicChain* chain, std::string* error,
                   const UrdfLoadOptions& options = UrdfLoadOptions());

// World pose of every link of `links` at q, using `chain` (which may differ from the loaded one in
// X_WA and X_TE: the scene's base and EPM mount).
std::vector<Eigen::Isometry3d> CalcUrdfLinkPoses(const controller::KinematicChain& chain,
                                                 const std::vector<UrdfLink>& links,
                                                 const Eigen::VectorXd& q);

}  // namespace capsim::sim
