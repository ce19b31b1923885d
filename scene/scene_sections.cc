// The table of scene sections (see scene_sections.h).
#include "scene/scene_sections.h"

namespace capsim::sim {

const std::vector<SceneSection>& SceneSections() {
  static const std::vector<SceneSection> sections = {
      {"arm", ParseArmSection},
      {"epm", ParseEpmSection},
      {"capsule", ParseCapsuleSection},
      {"tether", ParseTetherSection},
      {"floor", ParseFloorSection},
      {"barriers", ParseBarriersSection},
      {"physics", ParsePhysicsSection},
      {"contacts", ParseContactsSection},  // after the bodies and physics: names them, needs soft
      {"magnetics", ParseMagneticsSection},
      {"run", ParseRunSection},
      {"script", ParseScriptSection},
      {"control", ParseControlSection},
      {"trajectory", ParseTrajectorySection},  // after control: checks the gains exist
      {"localization", ParseLocalizationSection},
      {"expect", ParseExpectSection},
      {"render", ParseRenderSection},
  };
  return sections;
}

}  // namespace capsim::sim
