// A bounded, seeded mutation fuzz of the scene loader (runs in every build): the shipped scenes'
// text with bytes flipped, YAML punctuation inserted, lines dropped, duplicated or cut short, and
// the known pathological inputs. Each case must load or fail with the one input-error type
// (common/input_error.h), within a few seconds: any other exception, a crash or a hang (a watchdog
// aborts the test naming the case) is a defect. yaml-cpp's LoadAll, for one, never returns on a
// lone ',' (scene/scene_loader.cc says how the loader avoids it).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "scene/scene_loader.h"

namespace capsim::sim {
namespace {

std::string Source(const std::string& relative) {
  return std::string(CAPSIM_SOURCE_DIR) + "/" + relative;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// One mutation of `text`.
std::string Mutate(const std::string& text, std::mt19937_64& rng) {
  static const std::string kPunctuation = ",:[]{}-?|>&*!%@`'\"#\n\t ";
  std::string s = text;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && !s.empty(); ++e) {
    const std::size_t at = rng() % s.size();
    switch (rng() % 6) {
      case 0: s[at] = static_cast<char>(rng() % 256); break;                 // any byte
      case 1: s.insert(at, 1, kPunctuation[rng() % kPunctuation.size()]); break;
      case 2: s.erase(at, 1 + rng() % 16); break;
      case 3: s.resize(at); break;                                           // cut short
      case 4: {                                                              // a line twice
        const std::size_t begin = s.rfind('\n', at) == std::string::npos ? 0 : s.rfind('\n', at);
        const std::size_t end = s.find('\n', at);
        s.insert(begin, s.substr(begin, (end == std::string::npos ? s.size() : end) - begin));
        break;
      }
      default: s.insert(at, std::to_string(static_cast<long long>(rng()) % 100000)); break;
    }
  }
  return s;
}

class Watchdog {
 public:
  explicit Watchdog(std::chrono::seconds limit)
      : limit_(limit), thread_([this] { Watch(); }) {}
  ~Watchdog() {
    done_ = true;
    thread_.join();
  }
  void Start(const std::string& what) {
    what_ = what;
    started_ = std::chrono::steady_clock::now().time_since_epoch().count();
  }
  void Stop() { started_ = 0; }

 private:
  void Watch() {
    while (!done_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
      if (started_ != 0 && std::chrono::steady_clock::duration(now - started_) > limit_) {
        std::fprintf(stderr, "scene loader hung on: %s\n", what_.c_str());
        std::abort();
      }
    }
  }
  std::chrono::seconds limit_;
  std::atomic<bool> done_{false};
  std::atomic<long long> started_{0};
  std::string what_;
  std::thread thread_;
};

// Loads `yaml` as if it were `file`: true if it loaded, false for an input error; any other
// exception fails the test.
bool LoadOrReject(const std::string& yaml, const std::string& file, Watchdog* watchdog) {
  watchdog->Start(yaml.size() < 300 ? yaml : yaml.substr(0, 300) + "...");
  bool loaded = false;
  try {
    LoadSceneFromString(yaml, file);
    loaded = true;
  } catch (const SceneError&) {
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an input error: " << e.what() << "\nfor:\n" << yaml;
  }
  watchdog->Stop();
  return loaded;
}

TEST(SceneFuzz, PathologicalInputsAreRejectedAtOnce) {
  Watchdog watchdog(std::chrono::seconds(10));
  const std::string file = Source("scenes/sine.yaml");
  for (const char* yaml : {",", " ,", "# c\n,", ",\n,", "[", "{", "[:", "{:", "? ", "&a [*a]",
                           "*a", "!!binary x", "---\n---\n", "...", "%YAML 9.9\n---\n",
                           "a: !<tag> b", "\t", "\xff\xfe", "{a: [b, {c: [d, "}) {
    EXPECT_FALSE(LoadOrReject(yaml, file, &watchdog)) << yaml;
  }
}

TEST(SceneFuzz, MutatedShippedScenesLoadOrFailWithAnInputError) {
  Watchdog watchdog(std::chrono::seconds(10));
  std::mt19937_64 rng(20261220);
  int loaded = 0, rejected = 0;
  for (const char* name : {"scenes/line.yaml", "scenes/sine.yaml", "scenes/drag.yaml"}) {
    const std::string file = Source(name);
    const std::string text = ReadText(file);
    ASSERT_FALSE(text.empty()) << file;
    ASSERT_TRUE(LoadOrReject(text, file, &watchdog)) << file;
    for (int k = 0; k < 400; ++k) (LoadOrReject(Mutate(text, rng), file, &watchdog) ? loaded : rejected)++;
  }
  std::printf("1200 mutated scenes: %d loaded, %d rejected\n", loaded, rejected);
  // the mutations reach both sides: some leave a valid scene (a comment or a value within its
  // range changed), most do not
  EXPECT_GT(loaded, 20);
  EXPECT_GT(rejected, 600);
}

}  // namespace
}  // namespace capsim::sim
