#include "render/image.h"

#include "render/render_error.h"

namespace capsim::render {

void ValidateResolution(int width, int height, const std::string& what) {
  if (width < 1 || height < 1 || width > kMaxImageDimension || height > kMaxImageDimension) {
    throw RenderError(what + ": expected a resolution between 1x1 and " +
                      std::to_string(kMaxImageDimension) + "x" +
                      std::to_string(kMaxImageDimension) + " pixels, got " + std::to_string(width) +
                      "x" + std::to_string(height));
  }
}

Image::Image(int width, int height, Rgb fill) {
  ValidateResolution(width, height, "image");
  width_ = width;
  height_ = height;
  bytes_.resize(3 * static_cast<std::size_t>(width) * height);
  for (std::size_t i = 0; i < bytes_.size(); i += 3) {
    bytes_[i] = fill.r;
    bytes_[i + 1] = fill.g;
    bytes_[i + 2] = fill.b;
  }
}

}  // namespace capsim::render
