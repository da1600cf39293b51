// What the plate-bending report measures on one solution at one load level, the same way for
// the FEM and every DSEM variant so that PlateComparison can difference them (docs/validation.md).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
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

    // Lattice columns: per column i + n_x j (LatticeProbe::plastic_columns) the largest plastic
    // strain; the column stands on the sphere at first + (i, j) L.
    void add_lattice_columns(const std::vector<double> &columns, const Point &first, int n_x, double L)
    {
      for (std::size_t c = 0; c < columns.size(); ++c)
        {
          max_plastic_strain = std::max(max_plastic_strain, columns[c]);
          if (columns[c] > 0)
            plastic_columns.push_back({first[0] + double(c % n_x) * L, first[1] + double(c / n_x) * L, L, L, columns[c]});
        }
    }

    // FE cells of a box mesh with cells dx x dy from `origin`, each given as (centre x, centre y,
    // largest plastic strain): grouped into cell columns.
    void add_cell_columns(const std::vector<std::array<double, 3>> &cells, const Point &origin, double dx, double dy)
    {
      std::map<std::pair<long, long>, double> columns;
      for (const auto &c : cells)
        {
          double &e = columns[{std::lround(std::floor((c[0] - origin[0]) / dx)),
                               std::lround(std::floor((c[1] - origin[1]) / dy))}];
          e = std::max(e, c[2]);
        }
      for (const auto &[ij, e] : columns)
        {
          max_plastic_strain = std::max(max_plastic_strain, e);
          if (e > 0)
            plastic_columns.push_back({origin[0] + (ij.first + 0.5) * dx, origin[1] + (ij.second + 0.5) * dy, dx, dy, e});
        }
    }
  };
} // namespace dsemfem
