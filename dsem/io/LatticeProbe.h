// Measurements of a DSEM state for comparisons with FEM: displacements at arbitrary points
// (trilinear interpolation between sphere centres), the force transmitted through a plane
// between two sphere layers (bonds and cells that straddle it), and the plastic indicator per
// lattice column.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/system/DsemSystem.h"
#include "dsem/system/LatticeState.h"

#include <array>
#include <vector>

namespace dsem
{
  class LatticeProbe
  {
  public:
    using Point = std::array<double, 3>;

    explicit LatticeProbe(const DsemSystem &system);

    // Displacement at each point, interpolated trilinearly in the sphere-centre grid; points
    // outside the grid are clamped to it.
    std::vector<std::array<double, 3>> displacement_at(const VectorField &u, const std::vector<Point> &points) const;

    struct SectionForce
    {
      double position;                      // where the cut lies (between two sphere layers)
      std::array<double, 3> total{{0, 0, 0}}; // force of the lower side on the upper side
      std::vector<double> coordinate;       // per lattice line along `along` (sphere positions)
      std::vector<std::array<double, 3>> distribution; // force per line, summed through the thickness
    };
    // The cut normal to `axis` between the two sphere layers nearest to `position`. `along`: the
    // in-plane direction for the distribution.
    SectionForce section_force(const VectorField &u, const LatticeState &state, int axis, double position,
                               int along) const;

    // Largest equivalent plastic strain (j2) or bond plastic strain (spring) over the spheres of
    // each lattice column along `axis`, indexed by the two other grid indices (i + n_i j).
    std::vector<double> plastic_columns(const LatticeState &state, int axis) const;

  private:
    const DsemSystem &system_;
  };
} // namespace dsem
