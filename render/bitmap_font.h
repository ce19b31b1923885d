#pragma once
// The project's own 5x7 pixel font for printable ASCII (space to '~'), drawn straight into an RGB
// Image: the text line on video frames and the labels of plots, without a font library. Glyphs sit
// in 6-pixel cells (one column of spacing); other bytes (control, non-ASCII) draw as a hollow box.
#include <string>

#include "render/image.h"

namespace capsim::render {

inline constexpr int kGlyphWidth = 5;    // pixels, at scale 1
inline constexpr int kGlyphHeight = 7;   // pixels, at scale 1
inline constexpr int kGlyphAdvance = 6;  // pixels from one glyph's left edge to the next

// True for ' ' .. '~', the characters with a glyph of their own.
bool HasGlyph(char c);
// Whether pixel (col, row) of c's glyph is lit; col in [0, 5), row in [0, 7) from the top.
// Out-of-range positions are unlit.
bool GlyphPixel(char c, int col, int row);

// Size of `text` drawn at integer `scale` (each font pixel a scale x scale block), pixels.
int TextWidth(const std::string& text, int scale = 1);
int TextHeight(int scale = 1);

// Draws `text` with its top-left corner at pixel (x, y); pixels outside the image are skipped.
// scale < 1 is treated as 1.
void DrawText(Image* image, int x, int y, const std::string& text, Rgb color, int scale = 1);

}  // namespace capsim::render
