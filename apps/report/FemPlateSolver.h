// The FEM side of the plate-bending report: one box mesh of the scene's plate, solved through
// the scene's load steps by the incremental Newton of fem/, measured at the comparison loads.
// The converged solutions of the comparison loads are kept so that the reference can be
// resampled at the points of any DSEM variant afterwards.
#pragma once

#include "apps/report/PlateBendingBenchmark.h"
#include "apps/report/PlateMeasurement.h"
#include "dsem/io/RunFolder.h"
#include "fem/FemSettings.h"

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fem
{
  class SolidMechanicsProblem;
  class FemPostProcessor;
} // namespace fem

namespace dsemfem
{
  class Scene;

  class FemPlateSolver
  {
  public:
    using Point = PlateMeasurement::Point;

    // Reads subsection FEM of the scene (a box mesh: no mesh file, no distortion) and sets up the
    // mesh and DoFs. quarter: the scene is the quarter x < a/2, y < b/2 of the benchmark's plate
    // with symmetry conditions on its inner faces; measurements are mapped onto the whole plate
    // (reflected displacements, section force x 2, reaction x 4, plastic columns in all four
    // quadrants). Throws dsem::InputError.
    FemPlateSolver(const Scene &scene, const PlateBendingBenchmark &benchmark, bool quarter);
    ~FemPlateSolver();

    // "24x24x2 Q2" (the whole plate's equivalent mesh; "quarter" when solved on a quarter).
    std::string label() const;
    bool quarter() const { return quarter_; }
    unsigned long n_dofs() const;
    unsigned long n_cells() const;
    const fem::FemSettings &settings() const { return settings_; }

    // Every load step; a measurement (lines of n_line_points on the top surface) at each
    // comparison load; fields (XDMF) into fields_directory when it is not empty. Throws
    // dsem::RunFailure when a step does not converge (collapse).
    void solve(dsem::RunFolder &folder, unsigned int n_line_points, const std::filesystem::path &fields_directory,
               const std::string &fields_name);

    const std::vector<PlateMeasurement> &measurements() const { return measurements_; }
    // The FEM displacements of comparison load i at arbitrary points of the plate.
    std::vector<Point> displacements(std::size_t i, const std::vector<Point> &points);

    double setup_seconds() const { return setup_seconds_; }
    double solve_seconds() const { return solve_seconds_; }
    unsigned int newton_iterations() const { return newton_iterations_; }

  private:
    PlateMeasurement measure(double pressure, unsigned int n_line_points);
    std::vector<Point> displacements_now(const std::vector<Point> &points) const;

    // A point of the whole plate in the quarter model, and the signs of (ux, uy) there.
    Point to_quarter(const Point &x, std::array<double, 2> &sign) const;

    const PlateBendingBenchmark &benchmark_;
    bool quarter_;
    fem::FemSettings settings_;
    std::unique_ptr<fem::SolidMechanicsProblem> problem_;
    std::unique_ptr<fem::FemPostProcessor> post_;
    std::vector<PlateMeasurement> measurements_;
    struct Saved;
    std::vector<std::unique_ptr<Saved>> saved_;
    double setup_seconds_ = 0, solve_seconds_ = 0;
    unsigned int newton_iterations_ = 0;
  };
} // namespace dsemfem
