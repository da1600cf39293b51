// What the FEM keeps at each quadrature point: the converged (committed) plastic state and
// stress, the trial values of the current Newton iterate or explicit step, and the energy and
// mass weight w_F(x) of the bridging overlap (1 outside it).
#pragma once

#include "fem/J2Plasticity.h"

namespace fem
{
  struct QuadraturePointData
  {
    J2Plasticity::State committed;
    J2Plasticity::State trial;
    J2Plasticity::Stress committed_stress;
    J2Plasticity::Stress trial_stress;
    double trial_plastic_work = 0; // w (sigma_old + sigma_trial)/2 : (eps_p,trial - eps_p,old) dV
    double weight = 1.0;

    // A load step converged (or an explicit step ended): the trial values become history.
    void commit()
    {
      committed = trial;
      committed_stress = trial_stress;
      trial_plastic_work = 0;
    }
  };
} // namespace fem
