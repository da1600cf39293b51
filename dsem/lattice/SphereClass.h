// Position class of a sphere from its number of bonds: interior 18, surface 13, edge 9,
// corner 6 on an intact box; anything else (crack tips, thin slivers) is "other".
#pragma once

#include <cstdint>

namespace dsem
{
  enum class SphereClass : std::uint8_t
  {
    interior = 0,
    surface = 1,
    edge = 2,
    corner = 3,
    other = 4
  };

  inline SphereClass sphere_class_from_bond_count(int n_bonds)
  {
    switch (n_bonds)
      {
      case 18: return SphereClass::interior;
      case 13: return SphereClass::surface;
      case 9: return SphereClass::edge;
      case 6: return SphereClass::corner;
      default: return SphereClass::other;
      }
  }
} // namespace dsem
