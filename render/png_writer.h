#pragma once
// PNG files of Images through libpng: 8-bit RGB, no interlace, fixed compression, so the same image
// gives the same file. Writes `path`.tmp and renames it, so a failure leaves no partial file.
#include <string>

#include "render/image.h"

namespace capsim::render {

// Throws RenderError "<path>: cannot write PNG: <reason>" (missing folder, no permission, disk
// full).
void WritePng(const Image& image, const std::string& path);

// Reads an 8-bit RGB or RGBA PNG (alpha dropped), for tests and `capsim render` checks. Throws
// RenderError "<path>: cannot read PNG: <reason>".
Image ReadPng(const std::string& path);

// Throws RenderError "<what> <path>: ..." unless a file can be created at `path` (its folder exists
// and is writable). Creates nothing that it leaves behind.
void CheckWritablePath(const std::string& path, const std::string& what);

}  // namespace capsim::render
