// The body: an axis-aligned box (a plate is a box thin in z), possibly with cracks, and with
// empty boxes (voids) cut out of it (a square tube is a box less its bore).
#pragma once

#include "dsem/model/Crack.h"
#include "dsem/model/Region.h"

#include <array>
#include <vector>

namespace dsem
{
  struct Geometry
  {
    std::array<double, 3> origin{{0, 0, 0}};
    std::array<double, 3> size{{1, 1, 1}};
    std::vector<Crack> cracks; // pre-existing cracks: no bond crosses them
    std::vector<Region> voids; // boxes: lattice sites strictly inside one hold no sphere

    // Does the point lie strictly inside the box (more than tol inside its every face)?
    static bool strictly_inside(const Region &box, const std::array<double, 3> &x, double tol)
    {
      for (int d = 0; d < 3; ++d)
        if (!(x[d] > box.lower[d] + tol && x[d] < box.upper[d] - tol))
          return false;
      return true;
    }

    std::array<double, 3> upper() const
    {
      return {{origin[0] + size[0], origin[1] + size[1], origin[2] + size[2]}};
    }
  };
} // namespace dsem
