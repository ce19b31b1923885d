// Scene sections for the static world and the run: floor, barriers, physics, magnetic model, run.
#include <set>

#include "scene/scene_sections.h"

namespace capsim::sim {
namespace {

using scene_yaml::MapReader;
using scene_yaml::Range;

void ReadBox(MapReader& r, BoxSpec* box) {
  r.Read("name", &box->name);
  r.Read("pose", &box->pose);
  r.Read("size", &box->size, Range::LeftOpen(0, 100));
  r.Read("friction", &box->friction, Range::Closed(0, 10));
  r.Finish();
  if (box->name.empty()) r.Fail("name", "expected a non-empty name");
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
    src.Fail(node, "barriers", "expected a list of boxes ({name, pose, size, friction}), got " +
                                   scene_yaml::Describe(node));
  }
  std::set<std::string> names{scene->floor.name};
  for (std::size_t i = 0; i < node.size(); ++i) {
    BoxSpec box;
    box.name = "barrier" + std::to_string(i);
    MapReader r(src, node[i], scene_yaml::Index("barriers", i));
    ReadBox(r, &box);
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
  r.Read("dt", &p.dt, Range::LeftOpen(0, 0.01));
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
  }}

}  // namespace capsim::sim
