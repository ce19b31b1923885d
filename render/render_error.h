#pragma once
// The one exception render/ throws: bad input found at the I/O edge (a resolution out of range, an
// unwritable output path, a mesh assimp cannot read, ffmpeg missing or failing). The message is one
// line naming the file or argument and what was expected, ready for main() to print before exit 2.
#include <stdexcept>
#include <string>

namespace capsim::render {

class RenderError : public std::runtime_error {
 public:
  explicit RenderError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace capsim::render
