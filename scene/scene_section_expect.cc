// Scene section `expect`: regression bounds on summary.json values, checked by `capsim run` on the
// (pooled) summary; each failed bound is named on stderr and the run exits 1.
//   expect:
//     lateral_deviation_mean_mm: {max: 1.1}
//     heading_error_max_rad: {max: 0.48}
//     max_magnetic_force_N: {min: 0.1, max: 5}
// Keys are summary keys (scene/summary_keys.h, SummaryKeys()); each bound has min and/or max.
#include <set>

#include "scene/scene_sections.h"
#include "scene/summary_keys.h"

namespace capsim::sim {

using scene_yaml::MapReader;
using scene_yaml::Range;

void ParseExpectSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  scene->expect.clear();
  if (!node.IsDefined() || node.IsNull()) return;
  if (!node.IsMap()) src.Fail(node, "expect", "expected a map of summary key -> {min, max}");
  std::vector<std::string> known;
  for (const char* k : SummaryKeys()) known.emplace_back(k);
  MapReader r(src, node, "expect");
  for (const std::string& key : known) {
    const YAML::Node v = r.Get(key);
    if (!v.IsDefined()) continue;
    MapReader b(src, v, r.KeyPath(key));
    ExpectBound bound;
    bound.key = key;
    bound.has_min = b.Read("min", &bound.min, Range::Any());
    bound.has_max = b.Read("max", &bound.max, Range::Any());
    b.Finish();
    if (!bound.has_min && !bound.has_max) r.Fail(key, "expected {min: ..} and/or {max: ..}");
    if (bound.has_min && bound.has_max && bound.min > bound.max) {
      r.Fail(key, "expected min <= max");
    }
    bound.where = src.Where(v, r.KeyPath(key)) + r.KeyPath(key);
    scene->expect.push_back(bound);
  }
  r.Finish();  // unknown summary keys, with the nearest known one suggested
}

}  // namespace capsim::sim
