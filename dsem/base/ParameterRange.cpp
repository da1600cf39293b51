#include "dsem/base/ParameterRange.h"

#include "dsem/base/InputError.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace dsem
{
  namespace
  {
    constexpr double inf = std::numeric_limits<double>::infinity();

    std::string format(double v)
    {
      if (std::isinf(v))
        return v > 0 ? "inf" : "-inf";
      std::ostringstream s;
      s.precision(12);
      s << v;
      return s.str();
    }
  } // namespace

  ParameterRange::ParameterRange(double lo, double hi, bool lo_open, bool hi_open)
    : lo_(lo), hi_(hi), lo_open_(lo_open), hi_open_(hi_open)
  {}

  ParameterRange ParameterRange::positive() { return {0.0, inf, true, true}; }
  ParameterRange ParameterRange::non_negative() { return {0.0, inf, false, true}; }
  ParameterRange ParameterRange::open(double lo, double hi) { return {lo, hi, true, true}; }
  ParameterRange ParameterRange::closed(double lo, double hi) { return {lo, hi, false, false}; }
  ParameterRange ParameterRange::half_open(double lo, double hi) { return {lo, hi, false, true}; }
  ParameterRange ParameterRange::at_least(double lo) { return {lo, inf, false, true}; }
  ParameterRange ParameterRange::greater_than(double lo) { return {lo, inf, true, true}; }

  bool ParameterRange::contains(double value) const
  {
    if (std::isnan(value))
      return false;
    const bool above = lo_open_ ? value > lo_ : value >= lo_;
    const bool below = hi_open_ ? value < hi_ : value <= hi_;
    return above && below && std::isfinite(value);
  }

  std::string ParameterRange::describe() const
  {
    return std::string(lo_open_ ? "(" : "[") + format(lo_) + ", " + format(hi_) + (hi_open_ ? ")" : "]");
  }

  void ParameterRange::check(const std::string &parameter, double value) const
  {
    if (!contains(value))
      throw InputError(parameter, format(value), describe());
  }
} // namespace dsem
