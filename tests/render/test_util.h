#pragma once
// Helpers shared by the render tests: a fresh temporary folder and image statistics.
#include <ftw.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "render/image.h"

namespace capsim::render::testing {

// Folders made by MakeTempDir, removed with their contents when the test program exits.
class TempDirRegistry {
 public:
  static TempDirRegistry& Get() {
    static TempDirRegistry registry;
    return registry;
  }
  void Add(const std::string& dir) { dirs_.push_back(dir); }
  ~TempDirRegistry() {
    for (const std::string& dir : dirs_) {
      nftw(
          dir.c_str(),
          [](const char* path, const struct stat*, int, struct FTW*) { return std::remove(path); },
          16, FTW_DEPTH | FTW_PHYS);
    }
  }

 private:
  std::vector<std::string> dirs_;
};

// A new empty folder under $TMPDIR (or /tmp), named after the test; removed at exit.
inline std::string MakeTempDir(const std::string& tag) {
  const char* base = std::getenv("TMPDIR");
  std::string pattern =
      std::string(base != nullptr ? base : "/tmp") + "/capsim_render_" + tag + "_XXXXXX";
  char* made = mkdtemp(pattern.data());
  if (made == nullptr) return std::string();
  TempDirRegistry::Get().Add(made);
  return made;
}

inline bool FileExists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

inline void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// Centroid (pixel-centre coordinates, u right, v down) and count of pixels that satisfy `pred`.
template <typename Pred>
int PixelCentroid(const Image& image, Pred pred, Eigen::Vector2d* centroid) {
  int count = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (pred(image.at(x, y))) {
        ++count;
        sum += Eigen::Vector2d(x + 0.5, y + 0.5);
      }
    }
  }
  if (count > 0 && centroid != nullptr) *centroid = sum / count;
  return count;
}

}  // namespace capsim::render::testing
