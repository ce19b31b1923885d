#include "render/bitmap_font.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace capsim::render {
namespace {

std::string GlyphBits(char c) {
  std::string bits;
  for (int row = 0; row < kGlyphHeight; ++row) {
    for (int col = 0; col < kGlyphWidth; ++col) bits += GlyphPixel(c, col, row) ? '#' : '.';
  }
  return bits;
}

TEST(BitmapFont, EveryPrintableCharacterHasItsOwnGlyph) {
  std::set<std::string> seen;
  for (char c = ' '; c <= '~'; ++c) {
    ASSERT_TRUE(HasGlyph(c));
    const std::string bits = GlyphBits(c);
    if (c == ' ') {
      EXPECT_EQ(bits.find('#'), std::string::npos);
    } else {
      EXPECT_NE(bits.find('#'), std::string::npos) << "blank glyph for '" << c << "'";
    }
    EXPECT_TRUE(seen.insert(bits).second) << "'" << c << "' looks like an earlier character";
  }
  EXPECT_FALSE(HasGlyph('\n'));
  EXPECT_FALSE(HasGlyph(static_cast<char>(0xC3)));  // UTF-8 lead byte
}

TEST(BitmapFont, UnknownBytesDrawAsAHollowBox) {
  const std::string box = GlyphBits('\t');
  EXPECT_EQ(box.substr(0, 5), "#####");
  EXPECT_EQ(box.substr(30, 5), "#####");
  EXPECT_EQ(box.substr(5, 5), "#...#");
  EXPECT_FALSE(GlyphPixel('A', 5, 0));
  EXPECT_FALSE(GlyphPixel('A', 0, -1));
}

TEST(BitmapFont, TextSizeCountsCellsAndScale) {
  EXPECT_EQ(TextWidth("", 3), 0);
  EXPECT_EQ(TextWidth("A"), 5);
  EXPECT_EQ(TextWidth("t=1.5 s"), 7 * 6 - 1);
  EXPECT_EQ(TextWidth("ab", 2), 2 * 11);
  EXPECT_EQ(TextHeight(3), 21);
}

// Drawing "L" at scale 2 lights exactly its glyph's pixels, as 2x2 blocks at the given corner.
TEST(BitmapFont, DrawTextLightsExactlyTheGlyphPixels) {
  Image image(20, 20, {0, 0, 0});
  const Rgb white{255, 255, 255};
  DrawText(&image, 3, 4, "L", white, 2);
  int lit = 0;
  for (int y = 0; y < 20; ++y) {
    for (int x = 0; x < 20; ++x) {
      const bool expected = x >= 3 && y >= 4 && GlyphPixel('L', (x - 3) / 2, (y - 4) / 2);
      EXPECT_EQ(image.at(x, y) == white, expected) << x << "," << y;
      lit += image.at(x, y) == white;
    }
  }
  EXPECT_EQ(lit, 4 * 11);  // 'L': 7 pixels of stem + 4 more of foot
}

TEST(BitmapFont, DrawingOffTheImageIsClipped) {
  Image image(8, 8, {0, 0, 0});
  DrawText(&image, -3, -3, "WWWW", {255, 0, 0}, 3);
  DrawText(&image, 6, 6, "M", {255, 0, 0}, 1);
  EXPECT_EQ(image.at(7, 7), (Rgb{255, 0, 0}));  // M: column 1 of row 1 is lit
}

}  // namespace
}  // namespace capsim::render
