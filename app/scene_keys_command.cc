// `capsim scene-keys [--scenes DIR] [--raw]`: prints the reference of every scene key (the
// Markdown of docs/scenes.md, made from the loader: scene/scene_keys.h). --raw prints what the
// loader recorded of each key, one per line, without the descriptions.
#include <iostream>
#include <memory>
#include <string>

#include "app/command_registry.h"
#include "scene/scene_keys.h"

namespace capsim::app {
namespace {

struct KeysArgs {
  std::string scenes = "scenes";
  bool raw = false;
};

CommandRegistration reg([](CLI::App& app) {
  auto args = std::make_shared<KeysArgs>();
  auto* cmd = app.add_subcommand("scene-keys", "print the reference of every scene key (docs/scenes.md)");
  cmd->add_option("--scenes", args->scenes, "folder of the shipped scenes (line, sine, drag)")
      ->capture_default_str();
  cmd->add_flag("--raw", args->raw, "the recorded keys only: path, type, default, range");
  cmd->callback([args] {
    if (args->raw) {
      std::string out;
      for (const auto& [path, k] : sim::RecordSceneKeys(args->scenes)) {
        out += path + "\t" + k.type + "\t" + k.default_value + "\t" + k.range + "\n";
      }
      std::cout << out << std::flush;
      return;
    }
    std::cout << sim::SceneKeysMarkdown(args->scenes) << std::flush;
  });
});

}  // namespace
}  // namespace capsim::app
