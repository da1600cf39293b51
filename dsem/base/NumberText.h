// A number as it appears in messages (errors, logs): the stream's shortest form with the given
// significant digits.
#pragma once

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
} // namespace dsem
