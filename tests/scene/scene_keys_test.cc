// The scene-key reference (scene/scene_keys.h): docs/scenes.md is the loader's own account of its
// keys, every described key is one the loader reads (and the other way round), the recorded
// types and ranges are the parsers', and a key a scene adds is recorded with [] for list indices.
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "scene/scene_keys.h"
#include "scene/scene_loader.h"
#include "scene/scene_yaml.h"

namespace capsim::sim {
namespace {

const std::string kScenes = std::string(CAPSIM_SOURCE_DIR) + "/scenes";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(SceneKeys, DocsScenesMdIsTheGeneratedReference) {
  const std::string path = std::string(CAPSIM_SOURCE_DIR) + "/docs/scenes.md";
  const std::string generated = SceneKeysMarkdown(kScenes);  // throws on an undescribed key
  const std::string committed = ReadFile(path);
  // compare line by line first, so a failure names the first line that differs
  std::istringstream a(committed), b(generated);
  std::string la, lb;
  for (int line = 1; std::getline(a, la) && std::getline(b, lb); ++line) {
    ASSERT_EQ(la, lb) << path << ":" << line << " differs from `capsim scene-keys`; regenerate it "
                      << "from the repository root with: build/capsim scene-keys > docs/scenes.md";
  }
  EXPECT_TRUE(committed == generated)
      << path << " differs from `capsim scene-keys` (" << committed.size() << " vs "
      << generated.size() << " bytes); regenerate it from the repository root with: "
      << "build/capsim scene-keys > docs/scenes.md";
}

TEST(SceneKeys, EveryDescriptionNamesAKeyTheLoaderReadsAndEveryKeyIsDescribed) {
  const auto keys = RecordSceneKeys(kScenes);
  std::set<std::string> described;
  for (const SceneKeyDoc& d : SceneKeyDocs()) {
    EXPECT_TRUE(described.insert(d.path).second) << "described twice: " << d.path;
    EXPECT_TRUE(keys.count(d.path)) << "described, but the loader never reads it: " << d.path;
    EXPECT_STRNE(d.unit, "") << d.path;
    EXPECT_STRNE(d.meaning, "") << d.path;
    // Markdown table cells
    EXPECT_EQ(std::string(d.meaning).find('|'), std::string::npos) << d.path;
    EXPECT_EQ(std::string(d.unit).find('|'), std::string::npos) << d.path;
    if (d.default_text) {
      EXPECT_EQ(std::string(d.default_text).find('|'), std::string::npos) << d.path;
    }
  }
  for (const auto& [path, record] : keys) {
    EXPECT_TRUE(described.count(path)) << "read by the loader, but not described: " << path;
  }
}

TEST(SceneKeys, RecordsTheParsersTypesDefaultsAndRanges) {
  const auto keys = RecordSceneKeys(kScenes);
  auto expect_key = [&](const std::string& path, const std::string& type,
                        const std::string& default_value, const std::string& range) {
    const auto it = keys.find(path);
    ASSERT_NE(it, keys.end()) << path << " not recorded";
    EXPECT_EQ(it->second.type, type) << path;
    EXPECT_EQ(it->second.default_value, default_value) << path;
    EXPECT_EQ(it->second.range, range) << path;
  };
  expect_key("tether.links", "integer", "20", "[1, 2000]");
  expect_key("physics.dt", "number", "0.001", "in [1e-05, 0.01]");
  expect_key("physics.friction_passes", "integer", "1", "[1, 16]");
  expect_key("physics.contact", "string", "", "");
  expect_key("barriers[].size", "[x, y, z]", "[1, 1, 1]", "each in (0, 100]");
  expect_key("barriers[].pose", "pose", "{position: [0, 0, 0], rpy: [0, 0, 0]}", "");
  expect_key("expect.<summary key>.max", "number", "0", "");
  expect_key("expect.<summary key>.min", "number", "0", "");
  expect_key("capsule.mesh", "file", "", "an existing file (relative to the scene's folder)");
  expect_key("run.seed", "integer", "1", ">= 0");
  expect_key("control.damping", "map", "", "");
  // a pose's parts are folded into the pose; a summary key into expect.<summary key>
  EXPECT_FALSE(keys.count("barriers[].pose.position"));
  EXPECT_FALSE(keys.count("capsule.initial.rpy"));
  EXPECT_FALSE(keys.count("expect.lateral_deviation_mean_mm"));
  EXPECT_TRUE(keys.count("expect.<summary key>"));
  // the branch overrides reach the polyline, the field map and the custom camera
  EXPECT_TRUE(keys.count("trajectory.waypoints"));
  EXPECT_TRUE(keys.count("trajectory.corner_blend"));
  EXPECT_TRUE(keys.count("localization.sensors.map.step"));
  EXPECT_TRUE(keys.count("render.camera.fov_deg"));
}

TEST(SceneKeys, RecorderSeesTheKeysASceneAddsWithListIndicesAsBrackets) {
  // an open-loop scene of its own: the arm of the shipped scenes, two barriers away from the
  // capsule's default resting place, a script of EPM waypoints
  const std::string yaml = R"(
arm:
  urdf: ../urdf/rv6sdl.urdf
  q0: [0.321750554, 0.770547685, 1.897619224, 0.0, 0.473425745, 1.892546881]
barriers:
  - {name: left, pose: {position: [1.0, 0.5, 0.1]}, size: [0.1, 0.1, 0.1], friction: 0.4}
  - {pose: {position: [1.0, -0.5, 0.1]}, size: [0.1, 0.1, 0.1]}
script:
  waypoints:
    - {t: 0, epm_position: [0.2, 0.0, 0.12]}
    - {t: 1, epm_position: [0.3, 0.0, 0.12]}
)";
  std::map<std::string, scene_yaml::KeyRecord> keys;
  {
    scene_yaml::KeyRecorder recorder;
    const Scene scene = LoadSceneFromString(yaml, kScenes + "/keys_test.yaml");
    ASSERT_EQ(scene.barriers.size(), 2u);
    EXPECT_EQ(scene.barriers[1].name, "barrier1");
    ASSERT_EQ(scene.script.waypoints.size(), 2u);
    keys = recorder.keys();
  }
  for (const char* path :
       {"barriers", "barriers[].name", "barriers[].pose", "barriers[].pose.position",
        "barriers[].size", "barriers[].friction", "script.waypoints", "script.waypoints[].t",
        "script.waypoints[].q", "script.waypoints[].epm_position", "arm.urdf", "arm.q0",
        "tether.links", "physics.dt"}) {
    EXPECT_TRUE(keys.count(path)) << path << " not recorded";
  }
  EXPECT_EQ(keys["barriers[].size"].type, "[x, y, z]");
  EXPECT_EQ(keys["barriers[].size"].range, "each in (0, 100]");
  EXPECT_EQ(keys["barriers[].friction"].range, "in [0, 10]");
  for (const auto& [path, record] : keys) {
    for (std::size_t i = path.find('['); i != std::string::npos; i = path.find('[', i + 1)) {
      EXPECT_EQ(path.compare(i, 2, "[]"), 0) << "a list index left in the recorded path " << path;
    }
  }
}

}  // namespace
}  // namespace capsim::sim
