#pragma once
// Bad scene input (see common/input_error.h): thrown by the scene loader (scene/scene_loader.h)
// and by whatever rejects a scene value later (the world's construction), so that `capsim check`
// and `capsim run` reject the same scenes with the same message.
#include "common/input_error.h"

namespace capsim::sim {

using SceneError = capsim::InputError;

}  // namespace capsim::sim
