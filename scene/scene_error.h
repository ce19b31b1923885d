#pragma once
// Bad scene input: a malformed file, an unknown or mistyped key, a value out of range, a missing
// URDF or mesh, or a bad --set override. The message is one line that names the file, the line
// (when the YAML has one), the key path and what was expected, e.g.
//   scenes/line.yaml:12:3: tether.links: expected an integer >= 1, got 0
// Thrown only by the scene loader (scene/scene_loader.h); the app maps it to exit code 2.
#include <stdexcept>
#include <string>

namespace capsim::sim {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace capsim::sim
