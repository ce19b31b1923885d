// The unit and meaning of every scene key (scene/scene_keys.h); the loader supplies the rest.
#include "scene/scene_keys.h"

namespace capsim::sim {

const std::vector<SceneKeyDoc>& SceneKeyDocs() {
  static const std::vector<SceneKeyDoc> docs = {
  };
  return docs;
}

}  // namespace capsim::sim
