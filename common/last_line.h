#pragma once
// The last non-empty line of a text (a child process's stderr: its one-line error).
#include <sstream>
#include <string>

namespace capsim {

inline std::string LastLine(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace capsim
