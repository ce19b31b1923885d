#pragma once
// Loads an experiment from a YAML scene file into sim::Scene (scene/scene.h), strictly:
//  - every key is optional with the defaults of scene.h, except arm.urdf and arm.q0;
//  - malformed YAML, an unknown key or section (the nearest known key is suggested), a wrong type,
//    a value out of range (negative mass, zero links, non-finite numbers, lower > upper, dt <= 0,
//    ...), a missing URDF or mesh, a URDF with the wrong joints, a q0 of the wrong size or outside
//    the limits: SceneError, one line naming file, line, key path and what was expected;
//  - file paths resolve relative to the scene file and are stored absolute;
//  - `overrides` ("key.path=value", as given to --set; scene/scene_override.h) are applied to the YAML
//    tree in order before parsing, so they pass the same validation; errors name the override.
// Sections and their parsers: scene/scene_sections.h.
#include <string>
#include <vector>

#include "scene/scene.h"
#include "scene/scene_error.h"
#include "scene/scene_override.h"

namespace capsim::sim {

Scene LoadScene(const std::string& path, const std::vector<std::string>& overrides = {});

// The same from YAML text; `file` names it in messages and its folder anchors relative paths.
Scene LoadSceneFromString(const std::string& yaml, const std::string& file,
                          const std::vector<std::string>& overrides = {});

}  // namespace capsim::sim
