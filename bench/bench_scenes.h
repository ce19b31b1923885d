#pragma once
// What the simulator's benchmarks share: the shipped scenes' paths and extra overrides from the
// environment (CAPSIM_BENCH_SET="key=value;key=value", e.g. physics.dt=0.001).
#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

namespace capsim::bench {

// scenes/<name> of the source tree (CMake passes absolute source paths, so __FILE__ locates it).
inline std::string ScenePath(const std::string& name) {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind('/')) + "/../scenes/" + name;
}

inline std::vector<std::string> ExtraOverrides() {
  std::vector<std::string> out;
  const char* env = std::getenv("CAPSIM_BENCH_SET");
  if (!env) return out;
  const std::string s = env;
  for (std::size_t start = 0; start <= s.size();) {
    const std::size_t end = std::min(s.find(';', start), s.size());
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

}  // namespace capsim::bench
