#include "dsem/integrators/StableTimeStep.h"

#include "dsem/base/InputError.h"
#include "dsem/base/NumberText.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace dsem
{
  double StableTimeStep::bound(double omega_max, const DsemSettings &settings)
  {
    double dt = 2.0 / omega_max;
    if (settings.damping == Damping::rayleigh && settings.rayleigh_beta > 0)
      {
        const double xi = 0.5 * settings.rayleigh_beta * omega_max;
        dt *= std::sqrt(1 + xi * xi) - xi;
      }
    return dt;
  }

  double StableTimeStep::choose(const Analysis &analysis, const DsemSettings &settings, double bound,
                                double interior_step)
  {
    double dt = analysis.time_step_safety * bound;
    if (analysis.time_step > 0)
      {
        if (analysis.time_step > bound && !settings.allow_unstable_time_step)
          throw InputError("Analysis/time step", format("%.6g", analysis.time_step),
                           format("(0, %.6g] s: the rigorous stability bound of this lattice (L/c_P = %.6g s); "
                                  "0 chooses %.6g s automatically",
                                  bound, interior_step, analysis.time_step_safety * bound));
        dt = analysis.time_step;
      }
    if (analysis.end_time / std::max(dt, 1e-300) > 1e10)
      throw InputError("Analysis/end time", format("%.6g", analysis.end_time),
                       format("at most 1e10 time steps of %.6g s", dt));
    return dt;
  }
} // namespace dsem
