// Scene subsection FEM: how the deal.II finite-element module solves the scene's model (mesh,
// element, solvers, damping) and the FEM-only outputs (sample lines, section resultants), and
// subsection Buckling: a linear buckling analysis of the FEM model instead of the static run.
#pragma once

#include "apps/scene/SceneSchema.h"
#include "fem/FemSettings.h"

#include <deal.II/base/parameter_handler.h>

#include <string>

namespace dsemfem
{
  class FemSection
  {
  public:
    static void declare(SceneSchema &schema);
    // scene_file: a relative 'mesh file' is taken relative to the scene's directory. Throws
    // dsem::InputError naming the parameter.
    static fem::FemSettings parse(const dealii::ParameterHandler &prm, const std::string &scene_file = "");
  };
} // namespace dsemfem
