#pragma once
// The one exception for a user's mistake or an environment that cannot take the run: a malformed
// scene file, an unknown or mistyped key, a value out of range, a missing or unreadable URDF or
// mesh, a bad command-line argument, an output folder that cannot be created or written. The
// message is one line that names the file (and line, when there is one), the field or argument and
// what was expected, e.g.
//   scenes/line.yaml:12:3: tether.links: expected an integer >= 1, got 0
// The command line prints it and exits with code 2; a library throws it only at its input edge.
#include <stdexcept>

namespace capsim {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace capsim
