#pragma once
// An off-screen OpenGL context on Mesa's software rasterizer (OSMesa): no X server, no GPU. It
// renders into memory this object owns, RGBA bytes with the bottom row first (OpenGL's convention).
// One context is current per thread; MakeCurrent() before drawing if several exist.
#include <cstdint>
#include <vector>

namespace capsim::render {

class OsmesaContext {
 public:
  // Throws RenderError if the size is out of range (ValidateResolution) or beyond OSMesa's own
  // limit, or if Mesa cannot create the context. Leaves the new context current.
  OsmesaContext(int width, int height);
  ~OsmesaContext();
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;

  void MakeCurrent();
  int width() const { return width_; }
  int height() const { return height_; }
  // 4 * width * height bytes, r g b a per pixel, bottom row first. Complete after glFinish().
  const std::uint8_t* rgba() const { return buffer_.data(); }

 private:
  int width_;
  int height_;
  std::vector<std::uint8_t> buffer_;
  void* context_ = nullptr;  // OSMesaContext, kept opaque so this header needs no GL headers
};

}  // namespace capsim::render
