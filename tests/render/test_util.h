#pragma once
// Helpers shared by the render tests: a fresh temporary folder and image statistics.
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Core>
#include <fstream>
#include <string>

#include "render/image.h"

namespace capsim::render::testing {

// A new empty folder under $TMPDIR (or /tmp), named after the test.
inline std::string MakeTempDir(const std::string& tag) {
  const char* base = std::getenv("TMPDIR");
  std::string pattern =
      std::string(base != nullptr ? base : "/tmp") + "/capsim_render_" + tag + "_XXXXXX";
  char* made = mkdtemp(pattern.data());
  return made != nullptr ? std::string(made) : std::string();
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
