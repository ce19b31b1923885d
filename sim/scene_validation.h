#pragma once
// Whatever `capsim run` would reject before its first step, rejected up front and with the same
// message, so that `capsim check`, `capsim run` and `capsim sweep` accept exactly the same scenes
// and a rejected run leaves nothing on disk: the scene's world is built (contact model against the
// capsule's options, the tether, the arm's speed limits) and, for a scene with a trajectory, the
// closed loop's trajectory, controller and sensors; then all of it is discarded.
#include "scene/scene.h"
#include "sim/world.h"

namespace capsim::sim {

// Throws SceneError (common/input_error.h) naming the scene file and the field. `arm` may be null
// for a scene without an arm (a closed loop needs one).
void ValidateRunnable(const Scene& scene, const ArmModel* arm);

// Loads the scene's arm (if any) and validates the scene with it.
void ValidateRunnable(const Scene& scene);

}  // namespace capsim::sim
