// The body: an axis-aligned box (a plate is a box thin in z).
#pragma once

#include <array>

namespace dsem
{
  struct Geometry
  {
    std::array<double, 3> origin{{0, 0, 0}};
    std::array<double, 3> size{{1, 1, 1}};

    std::array<double, 3> upper() const
    {
      return {{origin[0] + size[0], origin[1] + size[1], origin[2] + size[2]}};
    }
  };
} // namespace dsem
