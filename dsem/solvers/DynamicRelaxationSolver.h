// Static equilibrium by dynamic relaxation: explicit steps with adaptive (Kilic-Madenci) or
// Cundall local damping at a frozen load level until the net force on free spheres is small.
// The answer of a static problem only; dynamic problems use ExplicitIntegrator directly.
#pragma once

#include "dsem/integrators/ExplicitIntegrator.h"
#include "dsem/system/DsemSystem.h"

namespace dsem
{
  class DynamicRelaxationSolver
  {
  public:
    struct Report
    {
      std::size_t steps = 0;
      double residual = 0;
      double force_scale = 0;
    };

    DynamicRelaxationSolver(DsemSystem &system, double time_step);

    // Relaxes at load time t from the current state. Throws dsem::RunFailure if it does not
    // converge within DsemSettings::max_relaxation_steps (or goes unstable).
    Report solve(double t);

    const ExplicitIntegrator &integrator() const { return integrator_; }
    ExplicitIntegrator &integrator() { return integrator_; }

  private:
    DsemSystem &system_;
    ExplicitIntegrator integrator_;
  };
} // namespace dsem
