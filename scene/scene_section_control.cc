// Scene section `control` (controller::ControlParams); `localization` is in scene_section_localization.cc.
//   control:
//     rate: 100                 # Hz, control, filtering and localization rate
//     model: dipole             # dipole | exact-point: the controller's wrench model and J_F
//                               # (absent: magnetics.model if it is one of those, else exact-point)
//     k_p: 40                   # N/(m s), > 0: f_dot_des = k_p e_p
//     k_o: 0.2                  # N m/s, > 0: tau_dot_des = k_o e_o
//     task_weights: {force_rate_scale: 1, torque_rate_scale: 0.01, heading_priority: 4}
//                               # W_x = diag(1/f_s^2 x3, priority/t_s^2 x3) (N/s, N m/s, > 0)
//     damping: {lambda: 0.05, variable: true, epsilon: 0.1, lambda_max: 0.2}
//     joint_limit_weighting: true   # Chan-Dubey W_q
//     joint_limit_margin: 0.01      # rad kept inside the joint limits
//     max_joint_speed: [..]         # rad/s per joint (absent: the arm's limits)
//     posture: {q_des: [..], weights: [..], k_null: 1}   # null-space task; q_des absent: arm.q0
//     filter: {position_time_constant: 0.05, heading_time_constant: 0.02, velocity_time_constant: 0.2}
//     feed_forward_gain: 1          # [0, 1]
//     feed_forward_source: estimate # estimate (the paper: filtered capsule rates) | desired (path rates)
//     normal_force: {gain: 2, target: 3}   # f_z hold: rate 1/s (0: off, the paper), target N
//                                   # (absent: the force at the first control step)
//     min_epm_height: 0.09          # m: the EPM centre never goes lower (the arm has no colliders)
//     torque_hold: {gain: 2}        # horizontal torque regulated to 0 at this rate, 1/s (0: off)
//     max_force: 5                  # N: the EPM motion may not raise |f| above it
//     min_coupling_force: 0.02      # N: below it the coupling counts as lost (hold)
//     max_coupling_distance: 0.2    # m: |p_c - p_a| above it counts as lost (hold)
//     singular_ratio: 1e-4
//     failure_time: 1.0             # s a failing status may last before the run stops
// Gains of the wrong sign or zero are rejected here; the whole parameter set is checked against
// the arm and magnets with controller::ValidateControlParams, blaming the key it names.
#include <string>

#include "scene/scene_chain.h"
#include "scene/scene_sections.h"

namespace capsim::sim {

using scene_yaml::MapReader;
using scene_yaml::Range;

namespace {

// "control.damping.lambda: expected ..." -> the node of the first key after "control."
YAML::Node BlameNode(MapReader& r, const std::string& message, std::string* key) {
  const std::string prefix = "control.";
  if (message.compare(0, prefix.size(), prefix) != 0) return r.node();
  const std::size_t end = message.find_first_of(".[: ", prefix.size());
  *key = message.substr(prefix.size(), end - prefix.size());
  if (*key == "w_x") *key = "task_weights";
  if (*key == "k_n" || *key == "normal_force_target") *key = "normal_force";
  if (*key == "k_t") *key = "torque_hold";
  if (*key == "filter" || *key == "damping" || *key == "posture" || *key == "task_weights" ||
      r.node()[*key].IsDefined()) {
    return r.At(*key);
  }
  return r.node();
}

}  // namespace

void ParseControlSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  ControlSpec& spec = scene->control;
  spec = ControlSpec{};
  controller::ControlParams& p = spec.params;
  p.model = scene->magnetics.model == magnetics::WrenchModel::kDipole
                ? magnetics::WrenchModel::kDipole
                : magnetics::WrenchModel::kExactPoint;
  p.posture.q_des = scene->arm.q0;
  const int n = static_cast<int>(scene->arm.q0.size());
  if (!node.IsDefined() || node.IsNull()) return;
  MapReader r(src, node, "control");
  const bool rate_given = r.Read("rate", &p.rate, Range::LeftOpen(0, 1e5));
  if (!scene_yaml::RateFitsStep(p.rate, scene->physics.dt))  // physics is parsed before control
    r.Fail("rate", scene_yaml::RateStepMismatch(p.rate, scene->physics.dt) +
                       (rate_given ? "" : " (the default; set control.rate)"));
  std::string model;
  if (r.Read("model", &model)) {
    if (!magnetics::ParseWrenchModel(model.c_str(), &p.model) ||
        p.model == magnetics::WrenchModel::kExact) {
      r.Fail("model", "expected dipole or exact-point (a model with a Jacobian), got '" + model + "'");
    }
  }
  r.Require("k_p", "the position gain in N/(m s), > 0");
  r.Require("k_o", "the heading gain in N m/s, > 0");
  r.Read("k_p", &p.k_p, Range::Positive());
  r.Read("k_o", &p.k_o, Range::Positive());
  {
    MapReader w = r.Map("task_weights");
    double force_scale = 1, torque_scale = 1, priority = 1;
    w.Read("force_rate_scale", &force_scale, Range::Positive());
    w.Read("torque_rate_scale", &torque_scale, Range::Positive());
    w.Read("heading_priority", &priority, Range::Positive());
    w.Finish();
    p.w_x = controller::MakeTaskWeights(force_scale, torque_scale, priority);
  }
  {
    MapReader d = r.Map("damping");
    d.Read("lambda", &p.damping.lambda, Range::NonNegative());
    d.Read("variable", &p.damping.variable);
    d.Read("epsilon", &p.damping.epsilon, Range::NonNegative());
    d.Read("lambda_max", &p.damping.lambda_max, Range::NonNegative());
    d.Finish();
    if (p.damping.variable && !(p.damping.epsilon > 0)) {
      d.Fail("epsilon", "expected epsilon > 0 with variable damping");
    }
  }
  r.Read("joint_limit_weighting", &p.joint_limit_weighting);
  r.Read("joint_limit_margin", &p.joint_limit_margin, Range::LeftOpen(0, 1));
  if (r.Has("max_joint_speed")) {
    p.max_joint_speed = scene_yaml::ReadVector(src, r.Get("max_joint_speed"),
                                               r.KeyPath("max_joint_speed"), n, Range::Positive());
  }
  {
    MapReader ps = r.Map("posture");
    if (ps.Has("q_des")) {
      p.posture.q_des = scene_yaml::ReadVector(src, ps.Get("q_des"), ps.KeyPath("q_des"), n, Range::Any());
    }
    p.posture.w_J = Eigen::VectorXd::Ones(n);
    if (ps.Has("weights")) {
      p.posture.w_J = scene_yaml::ReadVector(src, ps.Get("weights"), ps.KeyPath("weights"), n,
                                             Range::NonNegative());
    }
    ps.Read("k_null", &p.posture.k_null, Range::NonNegative());
    ps.Finish();
  }
  {
    MapReader f = r.Map("filter");
    f.Read("position_time_constant", &p.filter.position_time_constant, Range::Closed(0, 10));
    f.Read("heading_time_constant", &p.filter.heading_time_constant, Range::Closed(0, 10));
    f.Read("velocity_time_constant", &p.filter.velocity_time_constant, Range::Closed(0, 10));
    f.Finish();
  }
  r.Read("feed_forward_gain", &p.feed_forward_gain, Range::Closed(0, 1));
  std::string ff_source;
  if (r.Read("feed_forward_source", &ff_source) &&
      !controller::ParseFeedForwardSource(ff_source.c_str(), &p.feed_forward_source)) {
    r.Fail("feed_forward_source", "expected estimate or desired, got '" + ff_source + "'");
  }
  {
    MapReader nf = r.Map("normal_force");
    nf.Read("gain", &p.k_n, Range::NonNegative());
    nf.Read("target", &p.normal_force_target, Range::Any());
    nf.Finish();
  }
  {
    MapReader th = r.Map("torque_hold");
    th.Read("gain", &p.k_t, Range::NonNegative());
    th.Finish();
  }
  r.Read("max_force", &p.max_force, Range::Positive());
  r.Read("min_epm_height", &p.min_epm_height, Range::Any());
  r.Read("min_coupling_force", &p.min_coupling_force, Range::NonNegative());
  r.Read("max_coupling_distance", &p.max_coupling_distance, Range::Positive());
  r.Read("singular_ratio", &p.singular_ratio, Range::Closed(1e-12, 0.5));
  r.Read("failure_time", &spec.failure_time, Range::LeftOpen(0, 1e6));
  r.Finish();

  // the whole set against the arm and the magnets (joint counts, speed limits vs the URDF, ...)
  magnetics::MagnetPair magnets;
  magnets.epm = scene->epm;
  magnets.capsule = scene->capsule.magnet;
  magnets.exact_axial_nodes = scene->magnetics.exact_axial_nodes;
  magnets.exact_azimuthal_nodes = scene->magnetics.exact_azimuthal_nodes;
  const std::string why = controller::ValidateControlParams(p, LoadSceneChain(*scene), magnets);
  if (!why.empty()) {
    std::string key;
    const YAML::Node at = BlameNode(r, why, &key);
    src.Fail(at, "", why);
  }
}

}  // namespace capsim::sim
