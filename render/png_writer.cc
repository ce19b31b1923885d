#include "render/png_writer.h"

#include <png.h>
#include <unistd.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include "render/render_error.h"

namespace capsim::render {
namespace {

// libpng reports errors by calling this and then longjmp-ing; keep the message for the exception.
struct PngErrorState {
  std::string message;
};

void OnPngError(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  if (state != nullptr) state->message = message;
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};

}  // namespace

void CheckWritablePath(const std::string& path, const std::string& what) {
  if (path.empty()) throw RenderError(what + ": expected a file path, got an empty string");
  // the file is written as path.tmp and renamed: a folder at path would fail only then
  if (std::filesystem::is_directory(path)) throw RenderError(what + " " + path + ": expected a file path, got a folder");
  const std::string probe = path + ".tmp";
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (f == nullptr) {
    throw RenderError(what + " " + path + ": cannot create the file: " + std::strerror(errno));
  }
  std::fclose(f);
  std::remove(probe.c_str());
}

void WritePng(const Image& image, const std::string& path) {
  const std::string tmp = path + ".tmp";
  auto fail = [&](const std::string& why) -> void {
    std::remove(tmp.c_str());
    throw RenderError(path + ": cannot write PNG: " + why);
  };
  if (image.width() < 1 || image.height() < 1) fail("the image is empty");
  std::FILE* file = std::fopen(tmp.c_str(), "wb");
  if (file == nullptr) fail(std::strerror(errno));
  PngErrorState state;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, OnPngError, OnPngWarning);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    std::fclose(file);
    fail("libpng could not allocate its state");
  }
  std::vector<png_bytep> rows(image.height());
  for (int y = 0; y < image.height(); ++y) {
    rows[y] = const_cast<png_bytep>(image.bytes().data() +
                                    3 * static_cast<std::size_t>(y) * image.width());
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    fail(state.message);
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, image.width(), image.height(), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  // fclose flushes: a full disk shows up here, not earlier
  if (std::fclose(file) != 0) fail(std::strerror(errno));
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(std::strerror(errno));
}

Image ReadPng(const std::string& path) {
  auto fail = [&](const std::string& why) -> void {
    throw RenderError(path + ": cannot read PNG: " + why);
  };
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) fail(std::strerror(errno));
  unsigned char signature[8];
  if (std::fread(signature, 1, 8, file.get()) != 8 || png_sig_cmp(signature, 0, 8) != 0) {
    fail("not a PNG file");
  }
  PngErrorState state;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, OnPngError, OnPngWarning);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    fail("libpng could not allocate its state");
  }
  Image image;
  std::vector<png_bytep> rows;
  std::vector<std::uint8_t> rgba;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail(state.message);
  }
  png_init_io(png, file.get());
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  const int width = static_cast<int>(png_get_image_width(png, info));
  const int height = static_cast<int>(png_get_image_height(png, info));
  const int color = png_get_color_type(png, info);
  if (png_get_bit_depth(png, info) != 8 ||
      (color != PNG_COLOR_TYPE_RGB && color != PNG_COLOR_TYPE_RGB_ALPHA)) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail("expected 8-bit RGB or RGBA");
  }
  const int channels = color == PNG_COLOR_TYPE_RGB ? 3 : 4;
  image = Image(width, height);
  rgba.resize(static_cast<std::size_t>(channels) * width * height);
  rows.resize(height);
  for (int y = 0; y < height; ++y)
    rows[y] = rgba.data() + static_cast<std::size_t>(channels) * width * y;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  std::uint8_t* out = image.mutable_bytes().data();
  for (std::size_t i = 0, n = static_cast<std::size_t>(width) * height; i < n; ++i) {
    for (int c = 0; c < 3; ++c) out[3 * i + c] = rgba[channels * i + c];
  }
  return image;
}

}  // namespace capsim::render
