// Scene sections shared by every method: Run, Material, Geometry, Boundary conditions, Loads,
// Analysis and Output. They describe the physical problem (dsem::Model); the method sections
// (DSEM, FEM, Coupling) say how to solve it.
#pragma once

#include "apps/scene/SceneSchema.h"
#include "dsem/model/Model.h"

#include <deal.II/base/parameter_handler.h>

#include <string>

namespace dsemfem
{
  struct SceneModules
  {
    bool dsem = true;
    bool fem = false;
    bool coupling = false;
    std::string name = "dsem"; // as written: dsem, fem or hybrid
  };

  class ModelSection
  {
  public:
    static void declare(SceneSchema &schema);
    static SceneModules parse_modules(const dealii::ParameterHandler &prm);
    // Throws dsem::InputError naming the parameter.
    static dsem::Model parse(const dealii::ParameterHandler &prm);
  };
} // namespace dsemfem
