#include "dsem/model/TimeFunction.h"

#include <sstream>

namespace dsem
{
  TimeFunction TimeFunction::constant(double value)
  {
    std::ostringstream s;
    s.precision(17);
    s << value;
    return {s.str(), [value](double) { return value; }};
  }
} // namespace dsem
