// Compiles a scene expression in the variable t into a dsem::TimeFunction (deal.II's
// FunctionParser, i.e. muparser syntax: + - * / ^, sin, exp, min, max, if(c, a, b), pi, ...).
#pragma once

#include "dsem/model/TimeFunction.h"

#include <string>

namespace dsemfem
{
  class TimeFunctionParser
  {
  public:
    // Throws dsem::InputError(parameter, expression, ...) if the expression does not parse or
    // does not evaluate to a finite number at t = 0.
    static dsem::TimeFunction parse(const std::string &expression, const std::string &parameter);
  };
} // namespace dsemfem
