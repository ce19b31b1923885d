// libFuzzer target for the scene loader (built with clang -fsanitize=fuzzer,address,undefined by
// scene/CMakeLists.txt when clang can; CTest runs it for a few seconds from the shipped scenes,
// docs/testing.md says how to run it longer). Each input is a scene file's text, as if it were
// scenes/fuzz.yaml (so the shipped scenes' relative URDF and mesh paths resolve and the loader
// goes all the way). Properties: the loader returns a scene or throws the one input-error type
// (anything else aborts), reads no memory it should not (ASan), has no undefined behaviour
// (UBSan), and returns within libFuzzer's -timeout and -rss_limit_mb (no hang, no runaway memory).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "scene/scene_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    capsim::sim::LoadSceneFromString(text, CAPSIM_SOURCE_DIR "/scenes/fuzz.yaml");
  } catch (const capsim::InputError&) {
    // a rejected scene: the expected answer to most inputs
  } catch (...) {
    std::abort();  // any other exception is a defect
  }
  return 0;
}
