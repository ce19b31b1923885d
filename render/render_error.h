#pragma once
// What render/ throws: bad input found at the I/O edge (a resolution out of range, an unwritable
// output path, a mesh assimp cannot read, ffmpeg missing or failing), as the one input-error type
// (common/input_error.h): one line naming the file or argument and what was expected.
#include "common/input_error.h"

namespace capsim::render {

using RenderError = capsim::InputError;

}  // namespace capsim::render
