#include "dsem/solvers/DynamicRelaxationSolver.h"

#include "dsem/base/RunFailure.h"

#include <sstream>

namespace dsem
{
  DynamicRelaxationSolver::DynamicRelaxationSolver(DsemSystem &system, double time_step)
    : system_(system), integrator_(system, time_step, system.settings().relaxation_damping)
  {
    integrator_.freeze_loads_at(0.0);
    integrator_.initialize(0.0);
  }

  DynamicRelaxationSolver::Report DynamicRelaxationSolver::solve(double t)
  {
    const DsemSettings &settings = system_.settings();
    integrator_.freeze_loads_at(t);
    Report report;
    const std::size_t check_every = 10;
    for (std::size_t k = 0; k < settings.max_relaxation_steps; ++k)
      {
        if (k % check_every == 0)
          {
            report.residual = integrator_.residual_norm();
            report.force_scale = integrator_.force_scale();
            if (report.residual <= settings.static_tolerance * report.force_scale || report.residual == 0.0)
              {
                report.steps = k;
                return report;
              }
          }
        integrator_.step();
      }
    std::ostringstream why;
    why << "dynamic relaxation at load time " << t << " did not converge in " << settings.max_relaxation_steps
        << " steps: residual " << integrator_.residual_norm() << " vs tolerance "
        << settings.static_tolerance * integrator_.force_scale()
        << "; raise DSEM/Static solver/max relaxation steps or use method = newton";
    throw RunFailure(why.str());
  }
} // namespace dsem
