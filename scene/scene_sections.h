#pragma once
// The top-level sections of a scene file, one parser each. A parser reads its own section into
// the Scene (an absent section is an undefined node: defaults, or an error for required keys) and
// rejects unknown keys; LoadScene rejects any top-level name that is not in this table.
//
// Adding a section (control, localization, expect, render, ...): add its fields to scene/scene.h,
// write `void ParseFooSection(...)` in its own scene/scene_section_foo.cc, declare it here and list
// it in Sections() (scene/scene_sections.cc). The table is explicit on purpose: self-registering
// objects in a static library are dropped by the linker when nothing references their file.
#include <vector>

#include <yaml-cpp/yaml.h>

#include "scene/scene.h"
#include "scene/scene_yaml.h"

namespace capsim::sim {

using SectionParser = void (*)(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                               Scene* scene);

struct SceneSection {
  const char* name;      // top-level key
  SectionParser parse;
};

// In parse order: a section may rely on those before it (script checks its joint vectors against
// the arm's URDF).
const std::vector<SceneSection>& SceneSections();

void ParseArmSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseEpmSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseCapsuleSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseTetherSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseFloorSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseBarriersSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParsePhysicsSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseContactsSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseMagneticsSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseRunSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseScriptSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseControlSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseTrajectorySection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseLocalizationSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseExpectSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);
void ParseRenderSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene);

}  // namespace capsim::sim
