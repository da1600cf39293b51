// How boundary bonds and cells are weighted against the interior (DESIGN §4.3).
#pragma once

namespace dsem
{
  enum class BoundaryRule
  {
    uniform, // interior stiffness on every bond (the seed's baseline)
    cell     // a bond gets (cells containing it) / (cells in the interior): 1/2 in a free face,
             // 1/4 along a free edge; exact for uniform strain in the centres convention
  };
} // namespace dsem
