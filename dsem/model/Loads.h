// External loads of a scene: pressures on bounding faces, forces on regions, body force.
#pragma once

#include "dsem/model/Region.h"
#include "dsem/model/TimeFunction.h"

#include <array>
#include <vector>

namespace dsem
{
  struct PressureLoad
  {
    Region face;        // a bounding face
    TimeFunction value; // [Pa]; positive pushes into the body (along the inward normal)
  };

  struct RegionForce
  {
    Region region;                   // total force on the region, shared equally by its nodes
    std::array<TimeFunction, 3> value; // [N]
  };

  struct Loads
  {
    std::vector<PressureLoad> pressures;
    std::vector<RegionForce> forces;
    std::array<double, 3> body_force{{0, 0, 0}}; // [N/m^3]
    TimeFunction body_force_factor = TimeFunction::constant(1.0);
  };
} // namespace dsem
