// The explicit time step of a DSEM run, the same on one rank (DsemSimulation) and on several
// (DistributedExplicitSolver): the rigorous bound 2/omega_max (reduced for stiffness-proportional
// Rayleigh damping), and the scene's step checked against it or chosen from it.
#pragma once

#include "dsem/model/Analysis.h"
#include "dsem/system/DsemSettings.h"

namespace dsem
{
  class StableTimeStep
  {
  public:
    // Central differences with C = beta K: dt <= 2/omega (sqrt(1 + xi^2) - xi), xi = beta omega / 2.
    static double bound(double omega_max, const DsemSettings &settings);

    // The step of a dynamic run: Analysis/time step when set (refused above the bound unless the
    // settings allow it), else time step safety x bound. Throws dsem::InputError naming the
    // parameter; interior_step (L/c_P) is quoted in the message.
    static double choose(const Analysis &analysis, const DsemSettings &settings, double bound, double interior_step);
  };
} // namespace dsem
