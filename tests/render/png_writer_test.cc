#include "render/png_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "render/render_error.h"
#include "test_util.h"

namespace capsim::render {
namespace {

using ::testing::MatchesRegex;

Image Gradient(int w, int h) {
  Image image(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      image.set(x, y,
                {static_cast<std::uint8_t>(x * 7), static_cast<std::uint8_t>(y * 13),
                 static_cast<std::uint8_t>((x * y) % 256)});
    }
  }
  return image;
}

TEST(PngWriter, RoundTripIsLossless) {
  const std::string dir = testing::MakeTempDir("png");
  const Image image = Gradient(37, 21);  // odd sizes catch row-stride mistakes
  WritePng(image, dir + "/frame.png");
  EXPECT_FALSE(testing::FileExists(dir + "/frame.png.tmp"));
  const Image back = ReadPng(dir + "/frame.png");
  EXPECT_EQ(back.width(), 37);
  EXPECT_EQ(back.height(), 21);
  EXPECT_EQ(back.bytes(), image.bytes());
}

TEST(PngWriter, SameImageGivesSameFile) {
  const std::string dir = testing::MakeTempDir("png_same");
  WritePng(Gradient(16, 9), dir + "/a.png");
  WritePng(Gradient(16, 9), dir + "/b.png");
  std::ifstream a(dir + "/a.png", std::ios::binary);
  std::ifstream b(dir + "/b.png", std::ios::binary);
  const std::string bytes_a((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string bytes_b((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  EXPECT_FALSE(bytes_a.empty());
  EXPECT_EQ(bytes_a, bytes_b);
}

TEST(PngWriter, UnwritablePathFailsNamingItAndLeavesNothing) {
  try {
    WritePng(Gradient(4, 4), "/nonexistent/dir/frame.png");
    FAIL() << "expected RenderError";
  } catch (const RenderError& e) {
    EXPECT_THAT(
        e.what(),
        MatchesRegex("/nonexistent/dir/frame.png: cannot write PNG: No such file or directory"));
  }
  EXPECT_THROW(CheckWritablePath("/nonexistent/dir/x.mp4", "video"), RenderError);
  const std::string dir = testing::MakeTempDir("png_ok");
  CheckWritablePath(dir + "/x.png", "frames");
  EXPECT_FALSE(testing::FileExists(dir + "/x.png.tmp"));
  EXPECT_FALSE(testing::FileExists(dir + "/x.png"));
}

TEST(PngWriter, ReadRejectsNonPng) {
  const std::string dir = testing::MakeTempDir("png_bad");
  testing::WriteTextFile(dir + "/fake.png", "not a png at all");
  EXPECT_THAT([&] { ReadPng(dir + "/fake.png"); },
              ::testing::ThrowsMessage<RenderError>(
                  MatchesRegex(".*fake.png: cannot read PNG: not a PNG file")));
}

}  // namespace
}  // namespace capsim::render
