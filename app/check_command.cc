// `capsim check SCENE [--set k=v ...]`: validates a scene and prints a one-screen summary of what it
// describes, ending with the EPM-capsule distance at the start and the magnetic wrench there
// (forward kinematics of arm.q0 through the URDF and the scene's EPM mount, then the scene's
// magnetic model). It builds the scene's world, so it rejects what `capsim run` would, with the
// same message. Bad input: one line on stderr, exit code 2, nothing on stdout (the summary is
// composed in full before anything is printed).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "controller/kinematic_chain.h"
#include "magnetics/wrench.h"
#include "app/command_registry.h"
#include "scene/pair_friction.h"
#include "app/scene_options.h"
#include "scene/scene_chain.h"
#include "sim/scene_validation.h"

namespace capsim::app {
namespace {

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string Vec(const Eigen::Vector3d& v, const char* format = "%.4g") {
  return "(" + Fmt(format, v.x()) + ", " + Fmt(format, v.y()) + ", " + Fmt(format, v.z()) + ")";
}

// Components below `tiny` are round-off: a q0 written to 9 decimals places the EPM within ~1e-9 m,
// which leaves ~1e-8 of the force sideways. Print them as 0 so that the summary shows the
// structure (force straight up, no torque).
Eigen::Vector3d Clean(const Eigen::Vector3d& v, double tiny) {
  Eigen::Vector3d out = v;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(out[k]) < tiny) out[k] = 0;
  }
  return out;
}

std::string Pose(const sim::PoseSpec& pose) {
  return Vec(pose.position) + " m, rpy " + Vec(pose.rpy) + " rad";
}

std::string MagnetLine(const magnetics::CylinderMagnet& m) {
  return "R " + Fmt("%.5g", m.radius * 1e3) + " mm, L " + Fmt("%.5g", m.length * 1e3) +
         " mm, Br " + Fmt("%.4g", m.remanence) + " T, |m| " +
         Fmt("%.5g", magnetics::DipoleMomentMagnitude(m)) + " A m^2";
}

std::string BoxLine(const sim::BarrierSpec& b) {
  using Shape = sim::BarrierSpec::Shape;
  std::string what;
  switch (b.shape) {
    case Shape::kBox: what = "box " + Vec(b.size) + " m"; break;
    case Shape::kSphere: what = "sphere R " + Fmt("%.4g", b.radius * 1e3) + " mm"; break;
    case Shape::kCylinder:
      what = "cylinder R " + Fmt("%.4g", b.radius * 1e3) + " mm, L " + Fmt("%.4g", b.length * 1e3) + " mm";
      break;
    case Shape::kPlane: what = "plane (normal: its z)"; break;
    case Shape::kHull:
      what = b.mesh.empty() ? "hull of " + std::to_string(b.points.size()) + " points"
                            : "hull of " + b.mesh + " x " + Fmt("%.4g", b.mesh_scale);
      break;
    case Shape::kMesh: what = "mesh " + b.mesh + " x " + Fmt("%.4g", b.mesh_scale); break;
  }
  return b.name + ": " + what + " at " + Vec(b.pose.position) + " m, rpy " + Vec(b.pose.rpy) +
         " rad, friction " + Fmt("%.3g", b.friction);
}

std::string Summarize(const sim::Scene& scene) {
  std::ostringstream o;
  const controller::KinematicChain chain = sim::LoadSceneChain(scene);
  const int n = chain.dof();
  o << "scene      " << scene.file << "\n";
  o << "arm        " << scene.arm.urdf << ": " << n << " revolute joints\n";
  o << "           base " << Pose(scene.arm.base) << "\n";
  o << "           EPM mount on flange " << Pose(scene.arm.epm_mount) << "\n";
  o << "           q0 (rad) [";
  for (int i = 0; i < n; ++i) o << (i ? ", " : "") << Fmt("%.4f", scene.arm.q0[i]);
  o << "]\n";
  o << "           joint speed limit "
    << (scene.arm.joint_speed_limit > 0 ? Fmt("%.4g", scene.arm.joint_speed_limit) + " rad/s"
                                        : std::string("from the URDF"))
    << "\n";
  o << "epm        " << MagnetLine(scene.epm) << "\n";
  const sim::CapsuleSpec& c = scene.capsule;
  o << "capsule    shell " << Fmt("%.4g", 2e3 * c.radius) << " mm x " << Fmt("%.4g", 1e3 * c.length)
    << " mm, mass " << Fmt("%.4g", 1e3 * c.mass) << " g, friction " << Fmt("%.3g", c.friction)
    << ", start " << Pose(c.initial) << "\n";
  o << "           magnet " << MagnetLine(c.magnet) << ", offset " << Vec(c.magnet_offset) << " m\n";
  const tether::TetherParams& t = scene.tether.params;
  const double l = t.length / t.links;
  o << "tether     " << t.links << " links x " << Fmt("%.4g", 1e3 * l) << " mm = "
    << Fmt("%.4g", t.length) << " m, diameter " << Fmt("%.4g", 1e3 * t.diameter) << " mm, mass "
    << Fmt("%.4g", 1e3 * t.mass) << " g, friction " << Fmt("%.3g", t.friction) << "\n";
  o << "           EI " << Fmt("%.4g", t.bending_stiffness) << " N m^2 -> k = EI/l "
    << Fmt("%.4g", t.bending_stiffness / l) << " N m/rad; GJ " << Fmt("%.4g", t.torsional_stiffness)
    << " N m^2 -> " << Fmt("%.4g", t.torsional_stiffness / l) << " N m/rad; damping "
    << Fmt("%.4g", t.damping / l) << " N m s/rad per joint\n";
  o << "           root " << Pose(scene.tether.anchor) << ", "
    << (scene.tether.anchor_fixed ? "clamped" : "free (slides)")
    << "\n";
  o << "floor      " << BoxLine(scene.floor) << "\n";
  o << "barriers   " << scene.barriers.size() << "\n";
  for (const sim::BarrierSpec& b : scene.barriers) o << "           " << BoxLine(b) << "\n";
  // every pair's friction coefficient: contacts: entries, else the smaller of the two
  o << "friction   per pair (a pair not in contacts: takes the smaller of its two bodies' coefficients)\n";
  for (const sim::PairFriction& p : sim::FrictionTable(scene)) {
    o << "           " << p.a << " - " << p.b << ": " << Fmt("%.3g", p.friction)
      << (p.listed ? " (contacts:)" : "") << "\n";
  }
  for (const std::string& line : sim::UnusedFrictions(scene)) o << "           note: " << line << "\n";
  o << "physics    dt " << Fmt("%.4g", scene.physics.dt * 1e3) << " ms, gravity "
    << Vec(scene.physics.gravity) << " m/s^2, solver iterations " << scene.physics.solver_iterations
    << "\n";
  o << "magnetics  " << magnetics::WrenchModelName(scene.magnetics.model);
  if (scene.magnetics.model == magnetics::WrenchModel::kExact) {
    o << " (" << scene.magnetics.exact_axial_nodes << " x " << scene.magnetics.exact_azimuthal_nodes
      << " nodes)";
  }
  o << "\n";
  o << "run        " << Fmt("%.4g", scene.run.duration) << " s, seed " << scene.run.seed << ", log "
    << Fmt("%.4g", scene.run.log_rate) << " Hz\n";
  {
    // what a run costs, from this machine class's measurements (docs/outputs.md, "What a run
    // costs"): memory 90 MB plus Bullet's (3 links)^2 doubles; a step 15 us plus 0.85 us per link
    // (3 us more in closed loop); log.csv 13.5 bytes per value
    const bool closed = scene.trajectory.type != sim::TrajectorySpec::Type::kNone;
    const int trials = closed ? scene.run.trials : 1;
    const double steps = std::round(scene.run.duration / scene.physics.dt);
    const double rows = std::floor(scene.run.duration * scene.run.log_rate) + 1;
    const int links = scene.tether.params.links;
    const double columns = 34 + (scene.arm.urdf.empty() ? 0 : 6) + (closed ? 30 : 0);
    const double memory_mb = 90 + 72e-6 * links * links;
    const double step_us = 15 + 0.85 * links + (closed ? 3 : 0);
    o << "cost       per trial: " << Fmt("%.4g", steps) << " steps, about " << Fmt("%.3g", steps * step_us * 1e-6)
      << " s of wall time; log.csv " << Fmt("%.4g", rows) << " rows x " << Fmt("%.0f", columns) << " columns, about "
      << Fmt("%.3g", rows * columns * 13.5 / 1e6) << " MB; memory about " << Fmt("%.3g", memory_mb) << " MB"
      << (trials > 1 ? "; " + std::to_string(trials) + " trials" : std::string()) << "\n";
  }
  const sim::ScriptSpec& s = scene.script;
  if (s.kind == sim::ScriptSpec::Kind::kNone || s.waypoints.empty()) {
    o << "script     none (the arm holds q0 unless a controller drives it)\n";
  } else {
    o << "script     " << s.waypoints.size()
      << (s.kind == sim::ScriptSpec::Kind::kEpm ? " EPM-centre" : " joint") << " waypoints, t "
      << Fmt("%.4g", s.waypoints.front().t) << " .. " << Fmt("%.4g", s.waypoints.back().t) << " s";
    if (s.kind == sim::ScriptSpec::Kind::kEpm) {
      o << ", " << Vec(s.waypoints.front().epm_position) << " -> "
        << Vec(s.waypoints.back().epm_position) << " m";
    }
    o << "\n";
  }

  // the start: EPM centre frame from FK, capsule magnet from the capsule's initial pose
  const Eigen::Isometry3d X_WE = controller::CalcEpmPose(chain, scene.arm.q0);
  const Eigen::Isometry3d X_WC = c.initial.ToIsometry();
  const Eigen::Vector3d p_WCm = X_WC * c.magnet_offset;
  const Eigen::Vector3d p = p_WCm - X_WE.translation();
  const Eigen::Vector3d ma_hat = X_WE.linear().col(2);
  const Eigen::Vector3d mc_hat = X_WC.linear().col(2);
  const Eigen::Vector3d p_EoCm_E = X_WE.inverse() * p_WCm;
  if (std::abs(p_EoCm_E.z()) <= 0.5 * scene.epm.length &&
      std::hypot(p_EoCm_E.x(), p_EoCm_E.y()) <= scene.epm.radius) {
    throw UsageError(scene.file + ": arm.q0: the capsule magnet starts inside the EPM (EPM centre " +
                     Vec(X_WE.translation()) + " m, capsule magnet " + Vec(p_WCm) + " m)");
  }
  magnetics::MagnetPair pair;
  pair.epm = scene.epm;
  pair.capsule = c.magnet;
  pair.exact_axial_nodes = scene.magnetics.exact_axial_nodes;
  pair.exact_azimuthal_nodes = scene.magnetics.exact_azimuthal_nodes;
  if (const char* why = magnetics::ValidateWrenchInput(pair, p, ma_hat, mc_hat); why && *why) {
    throw UsageError(scene.file + ": magnetic wrench at the start: " + why);
  }
  const magnetics::Wrench w = magnetics::CalcWrench(scene.magnetics.model, pair, p, ma_hat, mc_hat);
  const double weight = c.mass * scene.physics.gravity.norm();
  o << "start      EPM centre " << Vec(Clean(X_WE.translation(), 1e-9)) << " m, magnetization "
    << Vec(Clean(ma_hat, 1e-9), "%.3f") << "\n";
  o << "           capsule magnet " << Vec(p_WCm) << " m, heading " << Vec(mc_hat, "%.3f") << "\n";
  o << "           EPM-capsule distance " << Fmt("%.4f", p.norm()) << " m (horizontal offset "
    << Fmt("%.4f", std::hypot(p.x(), p.y())) << " m, vertical " << Fmt("%.4f", -p.z()) << " m)\n";
  o << "           magnetic force " << Vec(Clean(w.force, 1e-6 * w.force.norm())) << " N, |f| " << Fmt("%.5g", w.force.norm())
    << " N (" << Fmt("%.3g", weight > 0 ? w.force.norm() / weight : 0) << " x the capsule's weight)\n";
  // torque scale: the force times the capsule's half-length, the torque a misalignment would give
  o << "           magnetic torque " << Vec(Clean(w.torque, 1e-6 * w.force.norm() * 0.5 * c.length)) << " N m, |tau| " << Fmt("%.4g", w.torque.norm())
    << " N m\n";
  return o.str();
}

CommandRegistration reg([](CLI::App& app) {
  auto* cmd = app.add_subcommand("check", "validate a scene and print a summary of what it describes");
  auto args = std::make_shared<SceneArgs>();
  AddSceneArgs(cmd, args.get());
  cmd->callback([args] {
    const sim::Scene scene = LoadSceneArgs(*args);
    const std::string summary = Summarize(scene);
    // whatever `capsim run` would reject, rejected here with the same message
    sim::ValidateRunnable(scene);
    std::cout << summary << std::flush;
  });
});

}  // namespace
}  // namespace capsim::app
