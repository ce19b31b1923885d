#pragma once
// The one exception for a user's mistake or an environment that cannot take the run: a malformed
// scene file, an unknown or mistyped key, a value out of range, a missing or unreadable URDF or
// mesh, a bad command-line argument, an output folder that cannot be created or written. The
// message is one line that names the file (and line, when there is one), the field or argument and
// what was expected, e.g.
//   scenes/line.yaml:12:3: tether.links: expected an integer >= 1, got 0
// The command line prints it and exits with code 2; a library throws it only at its input edge.
// A value quoted in the message keeps it one line: its line breaks and other control characters
// are written as escapes (\n, \r, \xNN).
#include <cstdio>
#include <stdexcept>
#include <string>

namespace capsim {

// `text` with its control characters (but tabs) escaped: one line.
inline std::string OneLine(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if ((u < 0x20 && c != '\t') || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

struct InputError : std::runtime_error {
  explicit InputError(const std::string& what) : std::runtime_error(OneLine(what)) {}
  explicit InputError(const char* what) : InputError(std::string(what)) {}
};

}  // namespace capsim
