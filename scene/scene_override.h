#pragma once
// `--set key.path=value` overrides of a scene's YAML tree, applied before the scene is parsed so
// that an overridden value passes exactly the same validation as one written in the file.
//   key.path  map keys joined by '.', list elements by [i] or .i (barriers[1].size, barriers.1.size);
//             missing maps on the way are created, an index may append one element (i == size)
//   value     parsed as YAML: 0.25, true, exact-point, [0.1, 0.2, 0.3], {position: [0, 0, 1]}
// Whether the key exists is decided by the parser (an unknown key is rejected there, naming the
// override). Bad syntax, a path through a scalar or an index past the end throws SceneError here.
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "scene/scene_error.h"

namespace capsim::sim {

struct AppliedOverride {
  std::string text;                  // the assignment as given, "tether.links=30"
  std::string key_path;              // canonical, "barriers[1].size"
  std::vector<std::string> created;  // key paths of maps/list elements the override created
};

// Applies `assignment` to *root (which may be null or undefined: an empty scene). `file` names the
// scene in messages: "scenes/line.yaml: --set tether.links: expected key.path=value".
AppliedOverride ApplyOverride(YAML::Node* root, const std::string& assignment,
                              const std::string& file);

}  // namespace capsim::sim
