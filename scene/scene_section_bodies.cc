// Scene sections for the bodies: the EPM magnet, the capsule (shell, mass, magnet) and the tether.
#include <cmath>

#include "scene/scene_sections.h"

namespace capsim::sim {
namespace {

using scene_yaml::MapReader;
using scene_yaml::Range;

std::string Num(double v) { return scene_yaml::FormatNumber(v); }

// An axially magnetized cylinder. Up to 1 m and 2 T: anything larger is a unit mistake (mm, G).
void ReadMagnet(MapReader& r, magnetics::CylinderMagnet* magnet) {
  r.Read("radius", &magnet->radius, Range::LeftOpen(0, 1));
  r.Read("length", &magnet->length, Range::LeftOpen(0, 1));
  r.Read("remanence", &magnet->remanence, Range::LeftOpen(0, 2));
}

}  // namespace

void ParseEpmSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  MapReader r(src, node, "epm");
  ReadMagnet(r, &scene->epm);
  r.Finish();
}

void ParseCapsuleSection(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                         Scene* scene) {
  MapReader r(src, node, "capsule");
  CapsuleSpec& c = scene->capsule;
  r.Read("radius", &c.radius, Range::LeftOpen(0, 0.5));
  r.Read("length", &c.length, Range::LeftOpen(0, 1));
  r.Read("mass", &c.mass, Range::LeftOpen(0, 100));
  if (r.Read("end_radius", &c.end_radius, Range::LeftOpen(0, 0.5)) && c.end_radius > c.radius) {
    r.Fail("end_radius", "expected at most capsule.radius = " + Num(c.radius) + " m, got " +
                             Num(c.end_radius));
  }
  if (c.end_radius < 0) c.end_radius = c.radius;
  r.Read("inertia", &c.inertia, Range::NonNegative());
  r.Read("magnet_offset", &c.magnet_offset, Range::Any());
  MapReader magnet = r.Map("magnet");
  ReadMagnet(magnet, &c.magnet);
  magnet.Finish();
  r.Read("friction", &c.friction, Range::Closed(0, 10));
  if (r.Read("rolling_friction", &c.rolling_friction, Range::Closed(0, c.radius))) c.rolling_resistance_given = true;
  if (r.Read("spinning_friction", &c.spinning_friction, Range::Closed(0, c.radius))) c.rolling_resistance_given = true;
  r.Read("contact_stiffness", &c.contact_stiffness, Range::LeftOpen(0, 1e9));
  r.Read("contact_damping", &c.contact_damping, Range::NonNegative());
  if (!r.Read("initial", &c.initial)) {
    // resting on the default floor (top at z = 0), horizontal, heading +x (Cz = Ry(pi/2) z = x)
    c.initial = PoseSpec{Eigen::Vector3d(0, 0, c.radius), Eigen::Vector3d(0, 0.5 * magnetics::kPi, 0)};
  }
  r.ReadFile("mesh", &c.mesh, "the capsule's mesh");
  r.Read("mesh_scale", &c.mesh_scale, Range::Positive());
  r.Finish();

  // the shell is a cylinder with hemispherical ends: its length includes both ends
  if (c.length < 2 * c.radius) {
    r.Fail("length", "expected at least the diameter 2 * capsule.radius = " + Num(2 * c.radius) +
                         " m (the length includes the rounded ends), got " + Num(c.length));
  }
  const Eigen::Vector3d& I = c.inertia;
  if (!I.isZero(0)) {
    // principal moments of a real body: all > 0 and each at most the sum of the other two
    if ((I.array() <= 0).any() || I.x() > I.y() + I.z() || I.y() > I.x() + I.z() ||
        I.z() > I.x() + I.y()) {
      r.Fail("inertia", "expected principal moments > 0 with each <= the sum of the other two "
                        "(or [0, 0, 0] for a solid capsule), got [" +
                            Num(I.x()) + ", " + Num(I.y()) + ", " + Num(I.z()) + "]");
    }
  }
  // the magnet must fit inside the shell's cylindrical part plus its caps
  const double radial = std::hypot(c.magnet_offset.x(), c.magnet_offset.y()) + c.magnet.radius;
  const double axial = std::abs(c.magnet_offset.z()) + 0.5 * c.magnet.length;
  if (radial > c.radius || axial > 0.5 * c.length) {
    r.Fail(magnet.node().IsDefined() ? "magnet" : "magnet_offset",
           "the capsule magnet (radius " + Num(c.magnet.radius) + " m, length " +
               Num(c.magnet.length) + " m, offset [" + Num(c.magnet_offset.x()) + ", " +
               Num(c.magnet_offset.y()) + ", " + Num(c.magnet_offset.z()) +
               "] m) does not fit inside the shell (radius " + Num(c.radius) + " m, length " +
               Num(c.length) + " m)");
  }
}

void ParseTetherSection(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                        Scene* scene) {
  MapReader r(src, node, "tether");
  TetherSpec& t = scene->tether;
  // Bullet's multibody keeps a dense (3 links)^2 buffer (btMultiBody::finalizeMultiDof): 0.29 GB
  // at 2000 links, 1.2 GB at 4000
  r.Read("links", &t.params.links, 1, kMaxTetherLinks);
  r.Read("length", &t.params.length, Range::LeftOpen(0, 100));
  r.Read("diameter", &t.params.diameter, Range::LeftOpen(0, 0.5));
  r.Read("mass", &t.params.mass, Range::LeftOpen(0, 100));
  r.Read("bending_stiffness", &t.params.bending_stiffness, Range::Positive());
  r.Read("torsional_stiffness", &t.params.torsional_stiffness, Range::Positive());
  r.Read("damping", &t.params.damping, Range::NonNegative());
  r.Read("friction", &t.params.friction, Range::Closed(0, 10));
  r.Read("contact_stiffness", &t.contact_stiffness, Range::LeftOpen(0, 1e9));
  r.Read("contact_damping", &t.contact_damping, Range::NonNegative());
  if (!r.Read("anchor", &t.anchor)) {
    // laid straight behind the capsule (parsed before the tether): the root `length` back from the
    // capsule's rear end along its heading, leaving along +x = the heading
    const Eigen::Isometry3d X_WC = scene->capsule.initial.ToIsometry();
    const Eigen::Vector3d heading = X_WC.linear().col(2);
    const Eigen::Vector3d p_WRear = X_WC * Eigen::Vector3d(0, 0, -0.5 * scene->capsule.length);
    Eigen::Isometry3d X_WK = Eigen::Isometry3d::Identity();
    X_WK.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), heading).toRotationMatrix();
    X_WK.translation() = p_WRear - t.params.length * heading;
    t.anchor = PoseSpec::FromIsometry(X_WK);
  }
  r.Read("anchor_fixed", &t.anchor_fixed);
  r.Read("self_contact", &t.self_contact);
  r.ReadFile("mesh", &t.mesh, "the tether link's mesh");
  r.Read("mesh_scale", &t.mesh_scale, Range::Positive());
  r.Finish();
}

}  // namespace capsim::sim
