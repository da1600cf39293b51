// Energy accounting of an explicit run: kinetic, strain, external work (loads and supports) and
// damping dissipation. For an undamped linear lattice the staggered kinetic energy
// 1/2 sum m v(n-1/2) v(n+1/2) makes kinetic + strain - work exactly invariant under central
// differences, so the balance error measures round-off and nonlinearity, not the time step.
#pragma once

#include <algorithm>
#include <cmath>

namespace dsem
{
  struct EnergyBalance
  {
    double kinetic = 0;           // 1/2 m |v|^2 at the integer step (mean of the half steps)
    double kinetic_staggered = 0; // 1/2 m v(n-1/2).v(n+1/2)
    double strain = 0;
    double external_work = 0;     // work of loads and support reactions since the start
    double dissipated = 0;        // by damping since the start
    double initial = 0;           // kinetic + strain at the start
    double energy_in = 0;         // initial + sum of |external work increments|
    double peak_strain = 0;

    // kinetic + strain + dissipated - external work - initial (0 for a perfect balance).
    double balance() const { return kinetic_staggered + strain + dissipated - external_work - initial; }
    // |balance| relative to the largest energy of the run.
    double relative_balance_error() const
    {
      const double scale = std::max({energy_in, peak_strain, std::abs(kinetic), 1e-300});
      return std::abs(balance()) / scale;
    }
  };
} // namespace dsem
