// Scene section `script`: open-loop waypoints for the arm, as joint vectors or EPM-centre positions.
//   script:
//     waypoints:
//       - {t: 0,  epm_position: [0.2, 0, 0.12]}     # s, m
//       - {t: 10, epm_position: [0.4, 0, 0.12]}
// or `q: [...]` (rad, one per joint, within arm.joint_limits) instead of epm_position. All
// waypoints are of one kind; times are >= 0 and strictly increasing.
#include "scene/scene_sections.h"

namespace capsim::sim {

using scene_yaml::FormatNumber;
using scene_yaml::MapReader;
using scene_yaml::Range;

void ParseScriptSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  ScriptSpec& script = scene->script;
  script = ScriptSpec{};
  MapReader r(src, node, "script");
  const YAML::Node list = r.Get("waypoints");
  r.Finish();
  if (!list.IsDefined() || list.IsNull()) return;
  const std::string list_path = r.KeyPath("waypoints");
  if (!list.IsSequence()) {
    src.Fail(list, list_path, "expected a list of {t, q} or {t, epm_position} waypoints, got " +
                                  scene_yaml::Describe(list));
  }
  const int dof = static_cast<int>(scene->arm.q0.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    MapReader w(src, list[i], scene_yaml::Index(list_path, i));
    ScriptWaypoint waypoint;
    const YAML::Node t = w.Require("t", "the waypoint's time in s");
    waypoint.t = scene_yaml::ReadDouble(src, t, w.KeyPath("t"), Range::NonNegative());
    const YAML::Node q = w.Get("q");
    const YAML::Node epm = w.Get("epm_position");
    w.Finish();
    if (q.IsDefined() == epm.IsDefined()) {
      w.Fail(q.IsDefined() ? "q" : "t",
             "expected exactly one of q (joint angles, rad) or epm_position (m)");
    }
    const ScriptSpec::Kind kind = q.IsDefined() ? ScriptSpec::Kind::kJoints : ScriptSpec::Kind::kEpm;
    if (i == 0) {
      script.kind = kind;
    } else if (kind != script.kind) {
      w.Fail(q.IsDefined() ? "q" : "epm_position",
             std::string("expected the same kind as the first waypoint (") +
                 (script.kind == ScriptSpec::Kind::kJoints ? "q" : "epm_position") + ")");
    }
    if (i > 0 && !(waypoint.t > script.waypoints.back().t)) {
      w.Fail("t", "expected a time after the previous waypoint's " +
                      FormatNumber(script.waypoints.back().t) + " s, got " + FormatNumber(waypoint.t));
    }
    if (kind == ScriptSpec::Kind::kJoints) {
      waypoint.q = scene_yaml::ReadVector(src, q, w.KeyPath("q"), dof, Range::Any());
      for (int j = 0; j < dof; ++j) {
        const Eigen::Vector2d& lim = scene->arm.joint_limits[static_cast<std::size_t>(j)];
        if (waypoint.q[j] < lim[0] || waypoint.q[j] > lim[1]) {
          src.Fail(q[static_cast<std::size_t>(j)], scene_yaml::Index(w.KeyPath("q"), j),
                   "expected a joint angle within the limits [" + FormatNumber(lim[0]) + ", " +
                       FormatNumber(lim[1]) + "] rad, got " + FormatNumber(waypoint.q[j]));
        }
      }
    } else {
      waypoint.epm_position = scene_yaml::ReadVector(src, epm, w.KeyPath("epm_position"), 3, Range::Any());
    }
    script.waypoints.push_back(waypoint);
  }
}

}  // namespace capsim::sim
