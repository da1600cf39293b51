// Small text helpers for the list-valued scene parameters (constraints, loads, probes):
// trimming, splitting at separators outside parentheses, strict number parsing.
#pragma once

#include <string>
#include <vector>

namespace dsem
{
  class SceneText
  {
  public:
    static std::string trim(const std::string &s);
    // Splits at `separator` where not inside (...); trims the parts; drops empty parts when
    // drop_empty (a trailing ';' is harmless).
    static std::vector<std::string> split_top_level(const std::string &s, char separator, bool drop_empty = false);
    // Splits "head : rest" at the first top-level ':'. Throws std::invalid_argument if missing.
    static std::pair<std::string, std::string> split_label(const std::string &s);
    // Whole string must be a finite number. Throws std::invalid_argument.
    static double to_double(const std::string &s);
  };
} // namespace dsem
