// Differences between a DSEM measurement and the FEM reference on the plate-bending benchmark
// (docs/validation.md, "Measures"):
// - displacement error per component and line: max |u_DSEM - u_FEM| / max |u_FEM| along the line,
//   with the FEM sampled at the DSEM's own points; a component whose FEM values on a line stay
//   below 1e-3 of its largest value on both lines is zero by symmetry there (uy on line I) and
//   left out; the reported error is the maximum over the lines;
// - internal force: |Q_DSEM - Q_FEM| / |Q_FEM| of the shear resultant on x = a/4, and the same for
//   the total z reaction (an equilibrium check: both must carry the whole load);
// - plastic zone: the plate seen from above on a raster, a pixel plastic when the column
//   (sphere or cell column) over it has plastic strain > 0; overlap = |A ∩ B| / |A ∪ B|
//   (Jaccard), not defined (NaN) when neither yields, 0 when only one does.
#pragma once

#include "apps/report/PlateBendingBenchmark.h"
#include "apps/report/PlateMeasurement.h"

#include <array>
#include <limits>
#include <vector>

namespace dsemfem
{
  class PlateComparison
  {
  public:
    static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    static constexpr unsigned int raster_pixels = 240; // per side

    std::array<double, 3> displacement{{nan, nan, nan}};           // max over lines
    std::array<std::array<double, 3>, 2> line_displacement{{{{nan, nan, nan}}, {{nan, nan, nan}}}}; // NaN: left out
    double force = nan;
    double reaction = nan;
    double plastic_overlap = nan;
    double plastic_area_dsem = 0, plastic_area_fem = 0; // [m^2]

    // fem_at_points: the FEM reference displacements at dsem.line_points.
    PlateComparison(const PlateBendingBenchmark &benchmark, const PlateMeasurement &dsem,
                    const std::array<std::vector<PlateMeasurement::Point>, 2> &fem_at_points,
                    const PlateMeasurement &fem);

    // Largest of the three displacement errors.
    double max_displacement_error() const;

    // The raster of a plastic zone: one flag per pixel, row-major in y.
    static std::vector<bool> rasterize(const PlateBendingBenchmark &benchmark,
                                       const std::vector<PlateMeasurement::PlasticColumn> &columns);
  };
} // namespace dsemfem
