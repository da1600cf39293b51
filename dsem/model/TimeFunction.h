// A scalar function of (simulated or pseudo) time given in a scene as an expression, e.g.
// "6e6*min(t/1e-3, 1)". The scene reader compiles the expression; dsem only calls it.
#pragma once

#include <functional>
#include <string>

namespace dsem
{
  struct TimeFunction
  {
    std::string expression = "0";
    std::function<double(double)> function = [](double) { return 0.0; };

    double operator()(double t) const { return function(t); }
    static TimeFunction constant(double value);
  };
} // namespace dsem
