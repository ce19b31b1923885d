// Scene sections for the static world and the run: floor, barriers, physics, magnetic model, run.
#include <set>

#include "scene/scene_sections.h"

namespace capsim::sim {
namespace {

using scene_yaml::MapReader;
using scene_yaml::Range;

void ReadBox(MapReader& r, BarrierSpec* box) {
  r.Read("name", &box->name);
  r.Read("pose", &box->pose);
  r.Read("size", &box->size, Range::LeftOpen(0, 100));
  r.Read("friction", &box->friction, Range::Closed(0, 10));
  r.Finish();
  if (box->name.empty()) r.Fail("name", "expected a non-empty name");
}

// A barrier of any shape (scene/scene.h BarrierSpec). Keys of another shape are errors, not
// ignored: a `radius` on a box would otherwise be a silent no-op.
void ReadBarrier(MapReader& r, BarrierSpec* b) {
  std::string shape = "box";
  r.Read("shape", &shape);
  using Shape = BarrierSpec::Shape;
  const std::pair<const char*, Shape> shapes[] = {{"box", Shape::kBox},         {"sphere", Shape::kSphere},
                                                  {"cylinder", Shape::kCylinder}, {"plane", Shape::kPlane},
                                                  {"hull", Shape::kHull},       {"mesh", Shape::kMesh}};
  bool known = false;
  for (const auto& [name, value] : shapes) {
    if (shape == name) b->shape = value, known = true;
  }
  if (!known) r.Fail("shape", "expected box, sphere, cylinder, plane, hull or mesh, got '" + shape + "'");
  auto only = [&](const char* key, bool allowed, const char* shapes_with_it) {
    if (!allowed && r.Has(key))
      r.Fail(key, "not a key of a " + shape + " barrier (only of " + shapes_with_it + ")");
  };
  const Shape s = b->shape;
  only("size", s == Shape::kBox, "box");
  only("radius", s == Shape::kSphere || s == Shape::kCylinder, "sphere, cylinder");
  only("length", s == Shape::kCylinder, "cylinder");
  only("points", s == Shape::kHull, "hull");
  only("mesh", s == Shape::kHull || s == Shape::kMesh, "hull, mesh");
  only("mesh_scale", s == Shape::kHull || s == Shape::kMesh, "hull, mesh");
  r.Read("name", &b->name);
  r.Read("pose", &b->pose);
  r.Read("size", &b->size, Range::LeftOpen(0, 100));
  if (s == Shape::kSphere || s == Shape::kCylinder) {
    r.Require("radius", "the radius in m, > 0");
    r.Read("radius", &b->radius, Range::LeftOpen(0, 100));
  }
  if (s == Shape::kCylinder) {
    r.Require("length", "the length along the barrier's z in m, > 0");
    r.Read("length", &b->length, Range::LeftOpen(0, 100));
  }
  if (s == Shape::kHull) {
    const YAML::Node points = r.Get("points");
    if (points.IsDefined() == r.Has("mesh"))
      r.Fail(points.IsDefined() ? "points" : "shape", "a hull needs exactly one of points (inline) or mesh (a file)");
    if (points.IsDefined()) {
      if (!points.IsSequence() || points.size() < 4)
        r.src().Fail(points, r.KeyPath("points"), "expected a list of at least 4 [x, y, z] points (m), got " + scene_yaml::Describe(points));
      for (std::size_t i = 0; i < points.size(); ++i) {
        const Eigen::VectorXd v = scene_yaml::ReadVector(r.src(), points[i], scene_yaml::Index(r.KeyPath("points"), i), 3, Range::Closed(-100, 100));
        b->points.emplace_back(v[0], v[1], v[2]);
      }
    }
  }
  if (s == Shape::kMesh) r.Require("mesh", "a mesh file (OBJ, STL, PLY, ...) relative to the scene");
  r.ReadFile("mesh", &b->mesh, "the barrier's mesh");
  r.Read("mesh_scale", &b->mesh_scale, Range::LeftOpen(0, 1000));
  r.Read("friction", &b->friction, Range::Closed(0, 10));
  r.Finish();
  if (b->name.empty()) r.Fail("name", "expected a non-empty name");
}

}  // namespace

void ParseFloorSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  MapReader r(src, node, "floor");
  ReadBox(r, &scene->floor);
}

void ParseBarriersSection(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                          Scene* scene) {
  scene->barriers.clear();
  if (!node.IsDefined() || node.IsNull()) return;
  if (!node.IsSequence()) {
    src.Fail(node, "barriers", "expected a list of barriers ({name, shape, pose, size, friction}), got " +
                                   scene_yaml::Describe(node));
  }
  std::set<std::string> names{scene->floor.name};
  for (std::size_t i = 0; i < node.size(); ++i) {
    BarrierSpec box;
    box.name = "barrier" + std::to_string(i);
    MapReader r(src, node[i], scene_yaml::Index("barriers", i));
    ReadBarrier(r, &box);
    // names identify bodies in logs and renders
    if (!names.insert(box.name).second) {
      r.Fail("name", "expected a unique name, '" + box.name + "' is already used");
    }
    scene->barriers.push_back(box);
  }
}

void ParsePhysicsSection(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                         Scene* scene) {
  MapReader r(src, node, "physics");
  PhysicsSpec& p = scene->physics;
  // above 10 ms a 20 mm capsule pressed by newtons of magnetic force cannot be resolved
  r.Read("dt", &p.dt, Range::Closed(kMinPhysicsDt, 0.01));
  r.Read("gravity", &p.gravity, Range::Closed(-100, 100));
  r.Read("solver_iterations", &p.solver_iterations, 1, 10000);
  std::string contact;
  if (r.Read("contact", &contact)) {
    if (contact == "soft") p.soft_contact = true;
    else if (contact == "bullet") p.soft_contact = false;
    else r.Fail("contact", "expected soft or bullet, got '" + contact + "'");
  }
  if (r.Read("friction_passes", &p.friction_passes, 1, PhysicsSpec::kMaxFrictionPasses) && !p.soft_contact)
    r.Fail("friction_passes", "expected only with contact: soft (Bullet's contact rows have no friction passes)");
  r.Finish();
}

void ParseMagneticsSection(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                           Scene* scene) {
  MapReader r(src, node, "magnetics");
  MagneticsSpec& m = scene->magnetics;
  std::string model;
  if (r.Read("model", &model) && !magnetics::ParseWrenchModel(model.c_str(), &m.model)) {
    r.Fail("model", "expected dipole, exact-point or exact, got '" + model + "'");
  }
  r.Read("exact_axial_nodes", &m.exact_axial_nodes, 1, 64);
  r.Read("exact_azimuthal_nodes", &m.exact_azimuthal_nodes, 3, 256);
  r.Finish();
}

void ParseRunSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  MapReader r(src, node, "run");
  RunSpec& run = scene->run;
  r.Read("duration", &run.duration, Range::LeftOpen(0, 1e6));
  r.Read("seed", &run.seed);
  const bool log_rate_given = r.Read("log_rate", &run.log_rate, Range::LeftOpen(0, 1e6));
  r.Read("trials", &run.trials, 1, 10000);
  r.Finish();
  // cross-section: physics is parsed before run
  if (run.duration < scene->physics.dt) {
    r.Fail("duration", "expected at least one physics step (physics.dt = " +
                           scene_yaml::FormatNumber(scene->physics.dt) + " s), got " +
                           scene_yaml::FormatNumber(run.duration));
  }
  if (run.log_rate > 1 / scene->physics.dt * (1 + 1e-12)) {
    r.Fail("log_rate", "expected at most the physics rate 1 / physics.dt = " +
                           scene_yaml::FormatNumber(1 / scene->physics.dt) + " Hz, got " +
                           scene_yaml::FormatNumber(run.log_rate));
  } else if (!scene_yaml::RateFitsStep(run.log_rate, scene->physics.dt)) {
    r.Fail("log_rate", scene_yaml::RateStepMismatch(run.log_rate, scene->physics.dt) +
                           (log_rate_given ? "" : " (the default; set run.log_rate)"));
  }
  // bounded cost: a trial's steps and its log's rows (about 1 kB each in log.csv)
  if (run.duration / scene->physics.dt > kMaxStepsPerTrial) {
    r.Fail("duration", "expected at most " + scene_yaml::FormatNumber(kMaxStepsPerTrial) +
                           " physics steps per trial (run.duration / physics.dt), got " +
                           scene_yaml::FormatNumber(run.duration / scene->physics.dt) + ": shorten the run or lengthen the step");
  }
  if (run.duration * run.log_rate > kMaxLogRowsPerTrial) {
    r.Fail(log_rate_given ? "log_rate" : "duration",
           "expected at most " + scene_yaml::FormatNumber(kMaxLogRowsPerTrial) +
               " log rows per trial (run.duration x run.log_rate, about 1 kB each in log.csv), got " +
               scene_yaml::FormatNumber(run.duration * run.log_rate) + ": lower run.log_rate or run.duration");
  }}

}  // namespace capsim::sim
