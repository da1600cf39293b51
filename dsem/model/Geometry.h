// The body: an axis-aligned box (a plate is a box thin in z), possibly with cracks.
#pragma once

#include "dsem/model/Crack.h"

#include <array>
#include <vector>

namespace dsem
{
  struct Geometry
  {
    std::array<double, 3> origin{{0, 0, 0}};
    std::array<double, 3> size{{1, 1, 1}};
    std::vector<Crack> cracks; // pre-existing cracks: no bond crosses them

    std::array<double, 3> upper() const
    {
      return {{origin[0] + size[0], origin[1] + size[1], origin[2] + size[2]}};
    }
  };
} // namespace dsem
