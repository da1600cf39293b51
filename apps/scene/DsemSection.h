// Scene subsection DSEM: how the discrete solid element method solves the scene's model.
#pragma once

#include "apps/scene/SceneSchema.h"
#include "dsem/system/DsemSettings.h"

#include <deal.II/base/parameter_handler.h>

namespace dsemfem
{
  class DsemSection
  {
  public:
    static void declare(SceneSchema &schema);
    // Throws dsem::InputError naming the parameter.
    static dsem::DsemSettings parse(const dealii::ParameterHandler &prm);
  };
} // namespace dsemfem
