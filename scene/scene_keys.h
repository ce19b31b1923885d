#pragma once
// The reference of every scene key (docs/scenes.md), made from the loader itself: the shipped
// scenes, and a few overrides that take the loader down its other branches, are loaded under a
// scene_yaml::KeyRecorder, which records each key's path, type, default and range as the section
// parsers read it; a table here adds what the parsers cannot know (the unit and the meaning). A
// key that the loader reads and the table does not describe, or a described key that the loader
// never reads, is an error, so the reference cannot drift from the loader. `capsim scene-keys`
// prints it; a test compares docs/scenes.md with it.
#include <map>
#include <string>
#include <vector>

#include "scene/scene_yaml.h"

namespace capsim::sim {

struct SceneKeyDoc {
  const char* path;     // as recorded: "barriers[].size", "expect.<summary key>.max"
  const char* unit;     // SI unit, "-" for none
  const char* meaning;  // what it sets, in a sentence or two
  const char* default_text = nullptr;  // when the field's own value before reading is not the default
};

const std::vector<SceneKeyDoc>& SceneKeyDocs();

// The type of the keys that the loader reads by hand, without a typed reader (lists it checks item
// by item, a key it only tests for): path -> type. Any other key without a recorded type is a map.
const std::map<std::string, std::string>& SceneKeyTypes();

// Loads scenes_dir/{line,sine,drag}.yaml and sine.yaml with the branch overrides under a recorder;
// returns every key that was read (paths with [] for list items, expect's summary keys as
// "expect.<summary key>").
std::map<std::string, scene_yaml::KeyRecord> RecordSceneKeys(const std::string& scenes_dir);

// The Markdown reference. Throws SceneError listing every key without a description and every
// description without a key.
std::string SceneKeysMarkdown(const std::string& scenes_dir);

}  // namespace capsim::sim
