// URDF -> KinematicChain. The chain is the path from the URDF's root link to the tip link: walking
// up from the tip through each link's parent joint and reversing. Along it
//   X_A,Lk = prod over the path's joints of X_origin * Rot(axis, q) (revolute) or X_origin (fixed),
// so fixed transforms are accumulated and folded into the next revolute joint's X_PJ; after the
// last revolute joint they split at the flange joint into X_LnT and X_TE. This reproduces urdfdom's
// (and every URDF consumer's) forward kinematics exactly, which tests/scene/chain_loader_test.cc
// checks against docs/robot.md's DH table.
//
// Messages name the element's line, found with tinyxml (urdfdom's own XML parser, part of its API):
// urdfdom itself only logs through console_bridge, which is captured here for its own rejections.
#include "scene/urdf_chain_loader.h"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

namespace capsim::sim {
namespace {

namespace fs = std::filesystem;

// Collects urdfdom's console_bridge errors during one parse, so they end up in the exception.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error_.empty())
      first_error_ = text;
  }
  const std::string& first_error() const { return first_error_; }

 private:
  std::string first_error_;
};

class ScopedHandler {
 public:
  explicit ScopedHandler(console_bridge::OutputHandler* handler) {
    console_bridge::useOutputHandler(handler);
  }
  ~ScopedHandler() { console_bridge::restorePreviousOutputHandler(); }
  ScopedHandler(const ScopedHandler&) = delete;
  ScopedHandler& operator=(const ScopedHandler&) = delete;
};

std::string Num(double x) {
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
}

// Lines of the <link> and <joint> elements, for messages.
class Lines {
 public:
  explicit Lines(const TiXmlDocument& doc) {
    const TiXmlElement* robot = doc.FirstChildElement("robot");
    if (robot == nullptr) return;
    for (const TiXmlElement* e = robot->FirstChildElement(); e != nullptr;
         e = e->NextSiblingElement()) {
      const char* name = e->Attribute("name");
      if (name != nullptr) rows_[std::string(e->Value()) + ":" + name] = e->Row();
    }
  }
  int Of(const std::string& tag, const std::string& name) const {
    const auto it = rows_.find(tag + ":" + name);
    return it == rows_.end() ? 0 : it->second;
  }

 private:
  std::map<std::string, int> rows_;
};

class Context {
 public:
  Context(std::string file, const Lines& lines) : file_(std::move(file)), lines_(lines) {}
  [[noreturn]] void Fail(const std::string& message) const { throw UrdfError(file_, 0, message); }
  [[noreturn]] void Fail(const std::string& tag, const std::string& name,
                         const std::string& message) const {
    throw UrdfError(file_, lines_.Of(tag, name), tag + " '" + name + "' " + message);
  }

 private:
  std::string file_;
  const Lines& lines_;
};

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return X;
}

std::string ResolveMesh(const Context& ctx, const std::string& link, const char* tag,
                        const std::string& filename, const fs::path& urdf_dir, bool check) {
  std::string name = filename;
  if (name.rfind("file://", 0) == 0) name = name.substr(7);
  if (name.find("://") != std::string::npos) {
    ctx.Fail("link", link,
             std::string("<") + tag + "> mesh '" + filename +
                 "': expected a path relative to the URDF or absolute (URI schemes such as "
                 "package:// are not supported)");
  }
  fs::path path(name);
  if (path.is_relative()) path = urdf_dir / path;
  path = path.lexically_normal();
  if (check && !fs::is_regular_file(path)) {
    ctx.Fail("link", link,
             std::string("<") + tag + "> mesh '" + filename +
                 "': expected an existing mesh file, not found at " + path.string());
  }
  return path.string();
}

UrdfGeometry ToGeometry(const Context& ctx, const std::string& link, const char* tag,
                        const urdf::GeometrySharedPtr& geometry, const urdf::Pose& origin,
                        const fs::path& urdf_dir, bool check_files) {
  if (!geometry) ctx.Fail("link", link, std::string("<") + tag + ">: expected a <geometry>");
  UrdfGeometry g;
  g.X_LG = ToIsometry(origin);
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  switch (geometry->type) {
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(*geometry);
      g.kind = UrdfGeometry::Kind::kMesh;
      g.scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      if (!(positive(g.scale.x()) && positive(g.scale.y()) && positive(g.scale.z()))) {
        ctx.Fail("link", link,
                 std::string("<") + tag + "> mesh '" + mesh.filename +
                     "' scale: expected three finite values > 0 (mesh units to m)");
      }
      g.mesh = ResolveMesh(ctx, link, tag, mesh.filename, urdf_dir, check_files);
      break;
    }
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(*geometry);
      g.kind = UrdfGeometry::Kind::kBox;
      g.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
      if (!(positive(g.size.x()) && positive(g.size.y()) && positive(g.size.z()))) {
        ctx.Fail("link", link,
                 std::string("<") + tag + "> box size: expected three values > 0 (m)");
      }
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cyl = static_cast<const urdf::Cylinder&>(*geometry);
      g.kind = UrdfGeometry::Kind::kCylinder;
      g.radius = cyl.radius;
      g.length = cyl.length;
      if (!(positive(g.radius) && positive(g.length))) {
        ctx.Fail("link", link,
                 std::string("<") + tag + "> cylinder: expected radius and length > 0 (m)");
      }
      break;
    }
    case urdf::Geometry::SPHERE: {
      g.kind = UrdfGeometry::Kind::kSphere;
      g.radius = static_cast<const urdf::Sphere&>(*geometry).radius;
      if (!positive(g.radius))
        ctx.Fail("link", link, std::string("<") + tag + "> sphere: expected radius > 0 (m)");
      break;
    }
  }
  return g;
}

void ReadInertial(const Context& ctx, const urdf::Link& link, UrdfLink* out) {
  if (!link.inertial) return;
  const urdf::Inertial& in = *link.inertial;
  if (!(std::isfinite(in.mass) && in.mass > 0)) {
    ctx.Fail("link", link.name, "<inertial><mass>: expected a mass > 0 (kg), got " + Num(in.mass));
  }
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  // a rigid body's principal moments are >= 0 and each is at most the sum of the other two
  const Eigen::Vector3d m =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();
  const double slack = 1e-12 * std::max(1.0, m.cwiseAbs().maxCoeff());
  if (!I.allFinite() || m.minCoeff() < -slack || m[2] > m[0] + m[1] + slack) {
    ctx.Fail(
        "link", link.name,
        "<inertial><inertia>: expected a physical inertia (kg m^2: principal moments >= 0, each at "
        "most the sum of the other two), got principal moments " +
            Num(m[0]) + ", " + Num(m[1]) + ", " + Num(m[2]));
  }
  out->has_inertial = true;
  out->mass = in.mass;
  out->X_LCcm = ToIsometry(in.origin);
  out->I_Ccm = I;
}

void ReadShapes(const Context& ctx, const urdf::Link& link, const fs::path& urdf_dir,
                bool check_files, UrdfLink* out) {
  for (const urdf::VisualSharedPtr& v : link.visual_array) {
    if (!v) continue;
    UrdfGeometry g =
        ToGeometry(ctx, link.name, "visual", v->geometry, v->origin, urdf_dir, check_files);
    if (v->material) {
      const urdf::Color& c = v->material->color;
      g.rgba = Eigen::Vector4d(c.r, c.g, c.b, c.a);
    }
    out->visuals.push_back(g);
  }
  for (const urdf::CollisionSharedPtr& c : link.collision_array) {
    if (!c) continue;
    out->collisions.push_back(
        ToGeometry(ctx, link.name, "collision", c->geometry, c->origin, urdf_dir, check_files));
  }
}

controller::RevoluteJoint ToRevolute(const Context& ctx, const urdf::Joint& joint,
                                     const Eigen::Isometry3d& X_PJ) {
  controller::RevoluteJoint out;
  out.name = joint.name;
  out.X_PJ = X_PJ;
  const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
  if (!(axis.allFinite() && axis.norm() > 1e-12)) {
    ctx.Fail("joint", joint.name, "<axis>: expected a nonzero rotation axis");
  }
  out.axis_J = axis.normalized();
  if (!joint.limits) ctx.Fail("joint", joint.name, "<limit>: expected lower, upper and velocity");
  const urdf::JointLimits& lim = *joint.limits;
  if (!(std::isfinite(lim.lower) && std::isfinite(lim.upper))) {
    ctx.Fail("joint", joint.name, "<limit>: expected finite lower and upper (rad)");
  }
  if (lim.lower > lim.upper) {
    ctx.Fail("joint", joint.name,
             "<limit>: expected lower <= upper (rad), got lower " + Num(lim.lower) + " > upper " +
                 Num(lim.upper));
  }
  if (!(std::isfinite(lim.velocity) && lim.velocity > 0)) {
    ctx.Fail("joint", joint.name,
             "<limit velocity>: expected a speed limit > 0 (rad/s), got " + Num(lim.velocity));
  }
  out.lower = lim.lower;
  out.upper = lim.upper;
  out.max_velocity = lim.velocity;
  return out;
}

// urdfdom rejects a revolute or prismatic joint whose <limit> is absent or lacks effort or
// velocity, but names neither the joint nor the line: check those first, with both.
void PrecheckJointLimits(const TiXmlDocument& doc, const Context& ctx) {
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    const char* type = j->Attribute("type");
    if (name == nullptr || type == nullptr) continue;  // urdfdom's own message covers these
    if (std::string(type) != "revolute" && std::string(type) != "prismatic") continue;
    const TiXmlElement* limit = j->FirstChildElement("limit");
    if (limit == nullptr)
      ctx.Fail("joint", name, "<limit>: expected lower, upper, velocity and effort");
    for (const char* attribute : {"velocity", "effort"}) {
      if (limit->Attribute(attribute) == nullptr) {
        ctx.Fail("joint", name,
                 std::string("<limit>: expected a ") + attribute + " attribute (" +
                     (std::string(attribute) == "velocity" ? "rad/s" : "N m") + ")");
      }
    }
  }
}

const char* TypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

}  // namespace

UrdfError::UrdfError(std::string file, int line, std::string detail)
    : capsim::InputError(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                         detail),
      file_(std::move(file)),
      line_(line),
      detail_(std::move(detail)) {}

UrdfArm LoadUrdfArm(const std::string& path, const UrdfLoadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in || fs::is_directory(path)) {
    throw UrdfError(path, 0, "cannot read the URDF (expected an existing, readable file)");
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string xml = buffer.str();

  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw UrdfError(
        path, doc.ErrorRow(),
        "malformed XML (column " + std::to_string(doc.ErrorCol()) + "): " + doc.ErrorDesc());
  }
  const Lines lines(doc);
  const Context ctx(path, lines);
  PrecheckJointLimits(doc, ctx);

  urdf::ModelInterfaceSharedPtr model;
  {
    CapturingHandler handler;
    ScopedHandler scoped(&handler);
    model = urdf::parseURDF(xml);
    if (!model) {
      ctx.Fail("not a valid URDF: " + (handler.first_error().empty()
                                           ? std::string("urdfdom rejected it")
                                           : handler.first_error()));
    }
  }

  const urdf::LinkConstSharedPtr tip = model->getLink(options.tip_link);
  if (!tip)
    ctx.Fail("link '" + options.tip_link +
             "' not found (expected the tip link of the arm's chain)");

  // root -> tip path: links[0] = root, joints[k] connects links[k] -> links[k+1]
  std::vector<urdf::LinkConstSharedPtr> path_links;
  for (urdf::LinkConstSharedPtr l = tip; l; l = l->getParent())
    path_links.insert(path_links.begin(), l);
  std::vector<urdf::JointConstSharedPtr> path_joints;
  for (size_t k = 1; k < path_links.size(); ++k) path_joints.push_back(path_links[k]->parent_joint);
  const std::string& root = path_links.front()->name;

  int revolute = 0, last_revolute = -1, flange = -1;
  std::string revolute_names;
  for (size_t k = 0; k < path_joints.size(); ++k) {
    const urdf::Joint& j = *path_joints[k];
    if (j.type == urdf::Joint::REVOLUTE) {
      revolute_names += (revolute ? ", " : "") + j.name;
      ++revolute;
      last_revolute = static_cast<int>(k);
    } else if (j.type != urdf::Joint::FIXED) {
      ctx.Fail("joint", j.name,
               std::string("(type ") + TypeName(j.type) +
                   "): expected revolute (with limits) "
                   "or fixed on the chain from '" +
                   root + "' to '" + options.tip_link + "'");
    }
  }
  if ((options.revolute_joints >= 0 && revolute != options.revolute_joints) || revolute == 0) {
    ctx.Fail("expected " +
             (options.revolute_joints >= 0 ? std::to_string(options.revolute_joints)
                                           : std::string(">= 1")) +
             " revolute joints from '" + root + "' to '" + options.tip_link + "', found " +
             std::to_string(revolute) + (revolute ? " (" + revolute_names + ")" : std::string()));
  }
  if (!options.flange_joint.empty()) {
    for (size_t k = last_revolute + 1; k < path_joints.size(); ++k) {
      if (path_joints[k]->name == options.flange_joint) flange = static_cast<int>(k);
    }
    if (flange < 0) {
      ctx.Fail("expected a fixed joint '" + options.flange_joint +
               "' (the tool flange) between the last revolute "
               "joint '" +
               path_joints[last_revolute]->name + "' and the tip link '" + options.tip_link + "'");
    }
  } else {
    flange = last_revolute;  // T = the last link
  }

  UrdfArm arm;
  arm.file = path;
  const fs::path urdf_dir = fs::absolute(fs::path(path)).parent_path();
  // X_acc: the current link's frame in the current mount frame
  Eigen::Isometry3d X_acc = Eigen::Isometry3d::Identity();
  UrdfLink::Mount mount = UrdfLink::Mount::kBody;
  int body = -1;
  for (size_t k = 0; k < path_links.size(); ++k) {
    if (k > 0) {
      const int jk = static_cast<int>(k) - 1;
      const urdf::Joint& j = *path_joints[jk];
      const Eigen::Isometry3d X_origin = ToIsometry(j.parent_to_joint_origin_transform);
      if (j.type == urdf::Joint::REVOLUTE) {
        arm.chain.joints.push_back(ToRevolute(ctx, j, X_acc * X_origin));
        body = static_cast<int>(arm.chain.joints.size()) - 1;
        X_acc.setIdentity();
      } else {
        X_acc = X_acc * X_origin;
      }
      if (jk ==
          flange) {  // this link is the flange T: what lies between the last body and it is X_LnT
        arm.chain.X_LnT = X_acc;
        X_acc.setIdentity();
        mount = UrdfLink::Mount::kFlange;
      }
    }
    if (k + 1 == path_links.size()) {  // the tip is E: what lies between T and it is X_TE
      arm.chain.X_TE = X_acc;
      X_acc.setIdentity();
      mount = UrdfLink::Mount::kEpm;
    }
    UrdfLink link;
    link.name = path_links[k]->name;
    link.mount = mount;
    link.body =
        mount == UrdfLink::Mount::kBody ? body : static_cast<int>(arm.chain.joints.size()) - 1;
    link.X_ML = X_acc;
    ReadInertial(ctx, *path_links[k], &link);
    ReadShapes(ctx, *path_links[k], urdf_dir, options.check_mesh_files, &link);
    arm.links.push_back(std::move(link));
  }
  for (const auto& [name, l] : model->links_) {
    bool on_path = false;
    for (const auto& p : path_links) on_path = on_path || p->name == name;
    if (!on_path) arm.ignored_links.push_back(name);
  }
  return arm;
}

bool LoadUrdfChain(const std::string& path, controller::KinematicChain* chain, std::string* error,
                   const UrdfLoadOptions& options) {
  try {
    *chain = LoadUrdfArm(path, options).chain;
    return true;
  } catch (const UrdfError& e) {
    *error =
        (e.line() > 0 ? "line " + std::to_string(e.line()) + ": " : std::string()) + e.detail();
    return false;
  }
}

std::vector<Eigen::Isometry3d> CalcUrdfLinkPoses(const controller::KinematicChain& chain,
                                                 const std::vector<UrdfLink>& links,
                                                 const Eigen::VectorXd& q) {
  const std::vector<Eigen::Isometry3d> X_WL = controller::CalcLinkPoses(chain, q);
  const Eigen::Isometry3d X_WT =
      chain.dof() > 0 ? X_WL.back() * chain.X_LnT : chain.X_WA * chain.X_LnT;
  const Eigen::Isometry3d X_WE = X_WT * chain.X_TE;
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(links.size());
  for (const UrdfLink& link : links) {
    switch (link.mount) {
      case UrdfLink::Mount::kBody:
        poses.push_back((link.body < 0 ? chain.X_WA : X_WL.at(link.body)) * link.X_ML);
        break;
      case UrdfLink::Mount::kFlange:
        poses.push_back(X_WT * link.X_ML);
        break;
      case UrdfLink::Mount::kEpm:
        poses.push_back(X_WE * link.X_ML);
        break;
    }
  }
  return poses;
}

}  // namespace capsim::sim
