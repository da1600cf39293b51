// An interval of allowed values for a real parameter, able to check a value and to describe
// itself in error messages ("(0, inf)", "[0, 0.5)").
#pragma once

#include <string>

namespace dsem
{
  class ParameterRange
  {
  public:
    static ParameterRange positive();                 // (0, inf)
    static ParameterRange non_negative();             // [0, inf)
    static ParameterRange open(double lo, double hi); // (lo, hi)
    static ParameterRange closed(double lo, double hi);
    static ParameterRange half_open(double lo, double hi); // [lo, hi)
    static ParameterRange at_least(double lo);              // [lo, inf)
    static ParameterRange greater_than(double lo);          // (lo, inf)

    bool contains(double value) const;
    std::string describe() const;

    // Throws InputError(parameter, value, describe()) unless contains(value) (NaN never does).
    void check(const std::string &parameter, double value) const;

  private:
    ParameterRange(double lo, double hi, bool lo_open, bool hi_open);

    double lo_, hi_;
    bool lo_open_, hi_open_;
  };
} // namespace dsem
