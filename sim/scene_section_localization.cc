// Scene section `localization` (pose feedback for the closed loop).
//   localization:
//     mode: truth-noise             # true capsule position + Gaussian noise (sensors: a later issue)
//     noise: 0.006                  # m, standard deviation per axis (the paper's 6 mm)
#include <string>

#include "sim/scene_sections.h"

namespace capsim::sim {

using scene_yaml::MapReader;
using scene_yaml::Range;

void ParseLocalizationSection(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                              Scene* scene) {
  LocalizationSpec& loc = scene->localization;
  loc = LocalizationSpec{};
  MapReader r(src, node, "localization");
  if (r.Read("mode", &loc.mode) && loc.mode != "truth-noise") {
    r.Fail("mode", loc.mode == "sensors"
                       ? "the sensors mode (magnetic + inertial localization) is not available "
                         "yet; expected truth-noise"
                       : "expected truth-noise, got '" + loc.mode + "'");
  }
  r.Read("noise", &loc.noise, Range::Closed(0, 1));
  r.Finish();
}

}  // namespace capsim::sim
