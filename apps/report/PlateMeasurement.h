// What the plate-bending report measures on one solution at one load level, the same way for
// the FEM and every DSEM variant so that PlateComparison can difference them (docs/validation.md).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace dsemfem
{
  struct PlateMeasurement
  {
    using Point = std::array<double, 3>;

    // A column of the plate (a DSEM sphere column or an FE cell column) seen from above: its xy
    // footprint [x - dx/2, x + dx/2] x [y - dy/2, y + dy/2] and the largest equivalent plastic
    // strain through the thickness.
    struct PlasticColumn
    {
      double x = 0, y = 0, dx = 0, dy = 0, plastic_strain = 0;
    };

    double pressure = 0; // [Pa]
    // Line I (y = a/2) and line II (x = a/4) on the top surface: where the displacements were
    // taken and their values.
    std::array<std::vector<Point>, 2> line_points;
    std::array<std::vector<Point>, 2> line_displacements;
    // Transverse shear resultant Q_z on x = a/4: z force the part x < a/4 exerts on the part x > a/4.
    double section_shear = 0;
    // Sum of the z reactions of all supports.
    double reaction_z = 0;
    std::vector<PlasticColumn> plastic_columns; // only columns with plastic strain > 0
    double max_plastic_strain = 0;
  };
} // namespace dsemfem
