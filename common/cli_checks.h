#pragma once
// Command-line checks for numbers, shared by capsim and capsim-control. CLI11's own
// PositiveNumber and NonNegativeNumber let NaN through (every comparison with it is false) and
// describe their range with the largest double written out in full (309 digits); these say
// "expected a finite number > 0, got nan" in one short line.
#include <cmath>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

namespace capsim::cli_checks {

namespace detail {

// The text as a finite number, or false.
inline bool FiniteNumber(const std::string& text, double* value) {
  const char* begin = text.c_str();
  char* end = nullptr;
  *value = std::strtod(begin, &end);
  return end != begin && *end == '\0' && std::isfinite(*value);
}

}  // namespace detail

// A finite number > 0.
inline CLI::Validator Positive() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        if (detail::FiniteNumber(text, &v) && v > 0) return "";
        return "expected a finite number > 0, got " + text;
      },
      "NUMBER > 0", "positive");
}

// A finite number >= 0.
inline CLI::Validator NonNegative() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        if (detail::FiniteNumber(text, &v) && v >= 0) return "";
        return "expected a finite number >= 0, got " + text;
      },
      "NUMBER >= 0", "non-negative");
}

}  // namespace capsim::cli_checks
