// Linear elastic fracture mechanics of a centre crack in a strip under remote tension: the crack
// opening at the crack centre with the finite-width factor of Tada, Paris & Irwin (The Stress
// Analysis of Cracks Handbook, centre-cracked strip), plane stress:
//   COD = 4 sigma a / E * V(a/b),  V(r) = -0.071 - 0.535 r + 0.169 r^2 + 0.020 r^3 - 1.071 ln(1 - r) / r,
// a = half crack length, b = half width (V -> 1 as r -> 0). The context value of the crack
// checks (tests/dsem/test_fracture.cpp) and of `dsemfem study crack-refinement`.
#pragma once

#include <cmath>

namespace dsem
{
  struct CentreCrackLefm
  {
    static double width_factor(double a_over_b)
    {
      const double r = a_over_b;
      return -0.071 - 0.535 * r + 0.169 * r * r + 0.020 * r * r * r - 1.071 * std::log(1 - r) / r;
    }
    static double opening(double sigma, double half_crack, double half_width, double young_modulus)
    {
      return 4 * sigma * half_crack / young_modulus * width_factor(half_crack / half_width);
    }
  };
} // namespace dsem
