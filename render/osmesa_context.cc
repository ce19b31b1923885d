#include "render/osmesa_context.h"

#include <GL/osmesa.h>

#include <string>

#include "render/image.h"
#include "render/render_error.h"

namespace capsim::render {

OsmesaContext::OsmesaContext(int width, int height) : width_(width), height_(height) {
  ValidateResolution(width, height, "render resolution");
  // 24-bit depth, no stencil or accumulation buffer: all the fixed-function renderer uses
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (ctx == nullptr) throw RenderError("OSMesa: cannot create an off-screen OpenGL context");
  context_ = ctx;
  buffer_.assign(4 * static_cast<std::size_t>(width) * height, 0);
  MakeCurrent();
  GLint max_width = 0;
  GLint max_height = 0;
  OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_width);
  OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_height);
  if (width > max_width || height > max_height) {
    OSMesaDestroyContext(ctx);
    context_ = nullptr;
    throw RenderError("render resolution: " + std::to_string(width) + "x" + std::to_string(height) +
                      " exceeds OSMesa's limit of " + std::to_string(max_width) + "x" +
                      std::to_string(max_height));
  }
}

OsmesaContext::~OsmesaContext() {
  if (context_ != nullptr) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void OsmesaContext::MakeCurrent() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE,
                         width_, height_)) {
    throw RenderError("OSMesa: cannot make the off-screen context current");
  }
}

}  // namespace capsim::render
