// The physical problem of a scene, independent of the method that solves it: DSEM, FEM and the
// hybrid all read this, so one scene can be solved by each and compared.
#pragma once

#include "dsem/model/Analysis.h"
#include "dsem/model/Constraint.h"
#include "dsem/model/Geometry.h"
#include "dsem/model/Loads.h"
#include "dsem/model/Material.h"
#include "dsem/model/OutputSettings.h"

#include <string>
#include <vector>

namespace dsem
{
  // Initial velocity of the spheres or nodes of a region (dynamic analyses).
  struct InitialVelocity
  {
    Region region;
    std::array<double, 3> value{{0, 0, 0}};
  };

  // A region whose Young's modulus is the material's times a factor (heterogeneous bodies,
  // stiffness contrasts).
  struct StiffnessRegion
  {
    Region region; // a box
    double factor = 1;
  };

  struct Model
  {
    std::string title;
    Material material;
    std::vector<StiffnessRegion> stiffness_regions;
    Geometry geometry;
    std::vector<Constraint> constraints;
    Loads loads;
    std::vector<InitialVelocity> initial_velocities;
    Analysis analysis;
    OutputSettings output;
  };
} // namespace dsem
