// Scene subsection Coupling: how a hybrid scene (modules = hybrid) joins its DSEM region to the
// FEM rest of the body: the region, the overlap band, the weight profile and the static solve.
#pragma once

#include "apps/scene/SceneSchema.h"
#include "coupling/CouplingSettings.h"

#include <deal.II/base/parameter_handler.h>

namespace dsemfem
{
  class CouplingSection
  {
  public:
    static void declare(SceneSchema &schema);
    // Throws dsem::InputError naming the parameter (checks that need the mesh and lattice are
    // coupling::OverlapWeights').
    static coupling::CouplingSettings parse(const dealii::ParameterHandler &prm);
  };
} // namespace dsemfem
