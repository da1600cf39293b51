#include "apps/report/PlateComparison.h"

#include <algorithm>
#include <cmath>

namespace dsemfem
{
  PlateComparison::PlateComparison(const PlateBendingBenchmark &benchmark, const PlateMeasurement &dsem,
                                   const std::array<std::vector<PlateMeasurement::Point>, 2> &fem_at_points,
                                   const PlateMeasurement &fem)
  {
    // The component's scale over both lines decides what counts as a symmetry zero.
    std::array<double, 3> overall{{0, 0, 0}};
    for (unsigned int l = 0; l < 2; ++l)
      for (const auto &u : fem_at_points[l])
        for (int c = 0; c < 3; ++c)
          overall[c] = std::max(overall[c], std::abs(u[c]));
    for (unsigned int l = 0; l < 2; ++l)
      for (int c = 0; c < 3; ++c)
        {
          double scale = 0, difference = 0;
          for (std::size_t i = 0; i < fem_at_points[l].size(); ++i)
            {
              scale = std::max(scale, std::abs(fem_at_points[l][i][c]));
              difference = std::max(difference, std::abs(dsem.line_displacements[l][i][c] - fem_at_points[l][i][c]));
            }
          if (scale <= 1e-3 * overall[c] || scale == 0)
            continue;
          line_displacement[l][c] = difference / scale;
          displacement[c] = std::isnan(displacement[c]) ? line_displacement[l][c]
                                                        : std::max(displacement[c], line_displacement[l][c]);
        }
    force = std::abs(dsem.section_shear - fem.section_shear) / std::abs(fem.section_shear);
    reaction = std::abs(dsem.reaction_z - fem.reaction_z) / std::abs(fem.reaction_z);

    const std::vector<bool> a = rasterize(benchmark, dsem.plastic_columns);
    const std::vector<bool> b = rasterize(benchmark, fem.plastic_columns);
    std::size_t n_a = 0, n_b = 0, n_both = 0, n_either = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      {
        n_a += a[i], n_b += b[i];
        n_both += a[i] && b[i];
        n_either += a[i] || b[i];
      }
    const double pixel = benchmark.length_x() * benchmark.length_y() / (double(raster_pixels) * raster_pixels);
    plastic_area_dsem = n_a * pixel;
    plastic_area_fem = n_b * pixel;
    if (n_either > 0)
      plastic_overlap = double(n_both) / double(n_either);
  }

  double PlateComparison::max_displacement_error() const
  {
    double e = 0;
    for (const double d : displacement)
      if (!std::isnan(d))
        e = std::max(e, d);
    return e;
  }

  std::vector<bool> PlateComparison::rasterize(const PlateBendingBenchmark &benchmark,
                                               const std::vector<PlateMeasurement::PlasticColumn> &columns)
  {
    const unsigned int n = raster_pixels;
    std::vector<bool> flags(std::size_t(n) * n, false);
    const double hx = benchmark.length_x() / n, hy = benchmark.length_y() / n;
    const auto &o = benchmark.origin();
    // Pixels whose centre o + (i + 1/2) h lies in [lo, hi].
    auto range = [n](double lo, double hi, double origin, double h) {
      const int first = std::max(0, int(std::ceil((lo - origin) / h - 0.5 - 1e-9)));
      const int last = std::min(int(n) - 1, int(std::floor((hi - origin) / h - 0.5 + 1e-9)));
      return std::make_pair(first, last);
    };
    for (const auto &c : columns)
      {
        if (!(c.plastic_strain > 0))
          continue;
        const auto [i0, i1] = range(c.x - 0.5 * c.dx, c.x + 0.5 * c.dx, o[0], hx);
        const auto [j0, j1] = range(c.y - 0.5 * c.dy, c.y + 0.5 * c.dy, o[1], hy);
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i)
            flags[std::size_t(j) * n + i] = true;
      }
    return flags;
  }
} // namespace dsemfem
