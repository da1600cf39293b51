// Numbers as they appear in messages (errors, logs): the stream's shortest form with the given
// significant digits, and printf-style lines of up to three numbers.
#pragma once

#include <cstdio>
#include <sstream>
#include <string>

namespace dsem
{
  inline std::string number_text(double v, int significant_digits = 6)
  {
    std::ostringstream s;
    s.precision(significant_digits);
    s << v;
    return s.str();
  }

  inline std::string format(const char *pattern, double a, double b = 0, double c = 0)
  {
    char text[256];
    std::snprintf(text, sizeof text, pattern, a, b, c);
    return text;
  }
} // namespace dsem
