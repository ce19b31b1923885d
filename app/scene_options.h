#pragma once
// The scene arguments shared by every command that takes a scene: `SCENE [--set key.path=value]...`.
//   SceneArgs args; AddSceneArgs(cmd, &args);   ...   sim::Scene scene = LoadSceneArgs(args);
// LoadSceneArgs turns a sim::SceneError into a UsageError (one line, exit code 2).
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "scene/scene.h"

namespace capsim::app {

struct SceneArgs {
  std::string path;               // the scene file
  std::vector<std::string> sets;  // "key.path=value", in the order given
};

// Adds the positional SCENE and the repeatable --set to `cmd`; `args` must outlive the parse.
void AddSceneArgs(CLI::App* cmd, SceneArgs* args);
sim::Scene LoadSceneArgs(const SceneArgs& args);

}  // namespace capsim::app
