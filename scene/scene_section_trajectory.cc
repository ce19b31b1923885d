// Scene section `trajectory`: the desired capsule path of the closed loop (controller/trajectory.h).
//   trajectory:
//     type: sine                # line | sine | polyline
//     start: [0.2, 0, 0.02]     # m, W (line, sine); absent: the capsule magnet's initial position
//     direction: [1, 0, 0]      # horizontal (line, sine)
//     length: 0.4               # m (line)
//     amplitude: 0.055          # m (sine)
//     wavelength: 0.2           # m (sine)
//     along_track_length: 0.4   # m (sine)
//     waypoints: [[0.2, 0], [0.3, 0.05, 0.02]]   # m (polyline; z defaults to the capsule's)
//     waypoints_csv: path.csv   # instead of waypoints: "x,y[,z]" lines, relative to the scene
//     corner_blend: 0.01        # m (polyline)
//     speed: 0.01               # m/s along the path
//     start_time: 1.0           # s the desired point holds at the start
//     transient: 5.0            # s after start_time excluded from the metrics
// Checked at load (they need arm, barriers and control, parsed before): the path stays in a
// barrier's footprint, is reachable with the EPM above it, and control.k_p / k_o are given.
#include "scene/scene_chain.h"
#include "scene/scene_sections.h"
#include "scene/scene_trajectory.h"

namespace capsim::sim {

using scene_yaml::MapReader;
using scene_yaml::Range;

void ParseTrajectorySection(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                            Scene* scene) {
  TrajectorySpec& t = scene->trajectory;
  t = TrajectorySpec{};
  if (!node.IsDefined() || node.IsNull()) return;
  MapReader r(src, node, "trajectory");
  const Eigen::Vector3d p0 = scene->capsule.initial.ToIsometry() * scene->capsule.magnet_offset;
  t.start = p0;
  std::string type;
  r.Require("type", "line, sine or polyline");
  r.Read("type", &type);
  if (type == "line") {
    t.type = TrajectorySpec::Type::kLine;
  } else if (type == "sine") {
    t.type = TrajectorySpec::Type::kSine;
  } else if (type == "polyline") {
    t.type = TrajectorySpec::Type::kPolyline;
  } else {
    r.Fail("type", "expected line, sine or polyline, got '" + type + "'");
  }
  const bool polyline = t.type == TrajectorySpec::Type::kPolyline;
  const bool sine = t.type == TrajectorySpec::Type::kSine;
  // keys of other types are errors, not silently ignored
  auto only = [&](const char* key, bool allowed) {
    if (!allowed && r.Has(key)) r.Fail(key, std::string("not a key of a ") + type + " trajectory");
  };
  only("start", !polyline);
  only("direction", !polyline);
  only("length", t.type == TrajectorySpec::Type::kLine);
  only("amplitude", sine);
  only("wavelength", sine);
  only("along_track_length", sine);
  only("waypoints", polyline);
  only("waypoints_csv", polyline);
  only("corner_blend", polyline);
  r.Read("start", &t.start, Range::Any());
  r.Read("direction", &t.direction, Range::Any());
  r.Read("length", &t.length, Range::Positive());
  r.Read("amplitude", &t.amplitude, Range::NonNegative());
  r.Read("wavelength", &t.wavelength, Range::Positive());
  r.Read("along_track_length", &t.along_track_length, Range::Positive());
  r.Read("corner_blend", &t.corner_blend, Range::NonNegative());
  r.Require("speed", "the speed along the path in m/s, > 0");
  r.Read("speed", &t.speed, Range::LeftOpen(0, 10));
  r.Read("start_time", &t.start_time, Range::NonNegative());
  r.Read("transient", &t.transient, Range::NonNegative());
  if (polyline) {
    const YAML::Node list = r.Get("waypoints");
    if (list.IsDefined() == r.Has("waypoints_csv")) {
      r.Fail(list.IsDefined() ? "waypoints" : "type",
             "a polyline needs exactly one of waypoints (inline) or waypoints_csv (a file)");
    }
    if (list.IsDefined()) {
      if (!list.IsSequence()) {
        src.Fail(list, r.KeyPath("waypoints"), "expected a list of [x, y] or [x, y, z] points");
      }
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string path = scene_yaml::Index(r.KeyPath("waypoints"), i);
        const Eigen::VectorXd v = scene_yaml::ReadVector(src, list[i], path, -1, Range::Any());
        if (v.size() != 2 && v.size() != 3) {
          src.Fail(list[i], path, "expected [x, y] or [x, y, z] (m), got " +
                                      std::to_string(v.size()) + " numbers");
        }
        t.waypoints.emplace_back(v[0], v[1], v.size() == 3 ? v[2] : p0.z());
      }
    } else {
      r.ReadFile("waypoints_csv", &t.waypoints_csv, "the waypoint CSV file");
      std::string why;
      if (!controller::LoadWaypointsCsv(t.waypoints_csv, p0.z(), &t.waypoints, &why)) {
        r.Fail("waypoints_csv", why);
      }
    }
  }
  r.Finish();

  std::string why;
  const std::unique_ptr<controller::Trajectory> trajectory = MakeSceneTrajectory(t, &why);
  if (!trajectory) {
    // "sine.amplitude: ..." -> blame trajectory.amplitude
    const std::size_t dot = why.find('.'), colon = why.find(':');
    std::string key = dot < colon ? why.substr(dot + 1, colon - dot - 1) : "type";
    key = key.substr(0, key.find_first_of("[."));
    src.Fail(r.At(key), "", "trajectory." + (dot < colon ? why.substr(dot + 1) : why));
  }
  if (t.transient >= trajectory->end_time() - t.start_time) {
    r.Fail("transient", "expected a start-up transient shorter than the path's " +
                            scene_yaml::FormatNumber(trajectory->end_time() - t.start_time) + " s");
  }
  if (!(scene->control.params.k_p > 0)) {
    src.Fail(node, "control", "a trajectory needs a control section with k_p and k_o");
  }
  why = CheckPathOnBarrier(*scene, *trajectory);
  if (!why.empty()) src.Fail(node, "trajectory", why);
  why = CheckPathReachable(*scene, LoadSceneChain(*scene), *trajectory);
  if (!why.empty()) src.Fail(node, "trajectory", why);
  if (scene->script.kind != ScriptSpec::Kind::kNone && !scene->script.waypoints.empty()) {
    src.Fail(node, "trajectory", "a scene drives the arm by a script or by a trajectory, not both");
  }
}

}  // namespace capsim::sim
