// What `dsemfem check stability` reports for a DSEM scene: the stable time step (the rigorous
// Gershgorin bound used by the integrator, a power-iteration estimate of the true critical step,
// the interior L / c_P), and the stability of the model itself - the number of negative
// eigenvalues of its constrained stiffness (an LDL^T inertia count of the whole scene when it is
// restrained, and the eigenvalues of a representative thin clamped strip with the scene's
// springs), with a verdict and its reasons.
#pragma once

#include "dsem/system/DsemSystem.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace dsem
{
  class StabilityAnalysis
  {
  public:
    struct Result
    {
      double time_step_bound = 0;     // rigorous, used by the integrator (times the safety factor)
      double time_step_estimate = 0;  // 2 / omega_max from power iteration (the true critical step)
      double interior_critical_step = 0; // L / c_P
      double scene_time_step = 0;     // fixed step of the scene (0: automatic)
      long scene_negative_pivots = -1; // -1: not computed (unrestrained or too large)
      long strip_negative_eigenvalues = 0;
      double strip_smallest_eigenvalue = 0; // relative to the largest
      bool stable = true;
      std::vector<std::string> reasons;
      nlohmann::json to_json() const;
    };

    // n_dof_limit: largest constrained system factorised for the inertia count.
    static Result analyse(const DsemSystem &system, std::size_t n_dof_limit = 3000000);
  };
} // namespace dsem
