// SCENE and --set for every scene-taking command (see scene_options.h).
#include "app/scene_options.h"

#include "app/command_registry.h"
#include "scene/scene_loader.h"

namespace capsim::app {

void AddSceneArgs(CLI::App* cmd, SceneArgs* args) {
  cmd->add_option("SCENE", args->path, "scene file (YAML)")->required();
  // one value per occurrence, so `--set a=1 scene.yaml` does not swallow the scene
  cmd->add_option("--set", args->sets,
                  "override one scene value, key.path=value (value as YAML; repeatable)")
      ->type_size(1)
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

sim::Scene LoadSceneArgs(const SceneArgs& args) {
  return sim::LoadScene(args.path, args.sets);
}

}  // namespace capsim::app
