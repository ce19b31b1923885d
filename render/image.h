#pragma once
// An 8-bit RGB raster, row-major from the top-left pixel: the common currency of the renderer, the
// bitmap font, the plotter, the PNG writer and the ffmpeg pipe (ffmpeg's rawvideo rgb24 layout).
#include <cstdint>
#include <string>
#include <vector>

namespace capsim::render {

// Largest width or height accepted anywhere in render/: 8192 px (8K video, 200 MB RGBA buffer).
// Beyond that a typo (an extra zero) would allocate gigabytes before failing.
inline constexpr int kMaxImageDimension = 8192;

// Throws RenderError naming `what` unless 1 <= width, height <= kMaxImageDimension.
void ValidateResolution(int width, int height, const std::string& what);

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

class Image {
 public:
  Image() = default;
  // Filled with `fill`. Throws RenderError if the size is out of range (ValidateResolution).
  Image(int width, int height, Rgb fill = {});

  int width() const { return width_; }
  int height() const { return height_; }
  // 3 * width * height bytes: r, g, b of (0,0), (1,0), ... then the next row down.
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }
  std::vector<std::uint8_t>& mutable_bytes() { return bytes_; }

  bool Contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  Rgb at(int x, int y) const {
    const std::uint8_t* p = &bytes_[3 * (static_cast<std::size_t>(y) * width_ + x)];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb c) {
    std::uint8_t* p = &bytes_[3 * (static_cast<std::size_t>(y) * width_ + x)];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  // set() that silently ignores pixels outside the image, for clipped drawing.
  void SetClipped(int x, int y, Rgb c) {
    if (Contains(x, y)) set(x, y, c);
  }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> bytes_;
};

}  // namespace capsim::render
