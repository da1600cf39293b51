// The hybrid side of the plate-bending report: the plate as FEM with a DSEM patch at its centre
// (the bridging overlap of coupling/), solved through the load steps by the monolithic hybrid
// Newton, measured like the other methods: lines through the hybrid field (lattice in the patch,
// FE elsewhere), the shear resultant on x = a/4 (FE nodal forces; the patch must not reach it),
// the support reactions and the plastic zone (FE cell columns outside the DSEM core, lattice
// columns inside the DSEM region).
#pragma once

#include "apps/report/PlateBendingBenchmark.h"
#include "apps/report/PlateMeasurement.h"
#include "dsem/io/RunFolder.h"

#include <memory>
#include <string>
#include <vector>

namespace coupling
{
  class HybridProblem;
  class HybridStaticSolver;
} // namespace coupling

namespace dsemfem
{
  class Scene;

  class HybridPlateSolver
  {
  public:
    // The report's scene overrides that make the hybrid model of the benchmark's plate: a patch
    // over the central `patch_fraction` of each side, FE cells of a/n_cells, an overlap of two
    // cells, the calibrated lattice with `layers` layers.
    static std::vector<std::string> overrides(const PlateBendingBenchmark &benchmark, double patch_fraction,
                                              unsigned int n_cells, unsigned int layers);

    // Builds the hybrid problem; throws dsem::InputError.
    HybridPlateSolver(const Scene &scene, const PlateBendingBenchmark &benchmark);
    ~HybridPlateSolver();

    unsigned long n_unknowns() const;
    std::size_t n_spheres() const;
    unsigned long n_fem_dofs() const;

    // Every load step, a measurement (lines of n_line_points) at each comparison load. Throws
    // dsem::RunFailure when a step does not converge.
    void solve(dsem::RunFolder &folder, unsigned int n_line_points);

    const std::vector<PlateMeasurement> &measurements() const { return measurements_; }
    double setup_seconds() const { return setup_seconds_; }
    double solve_seconds() const { return solve_seconds_; }
    unsigned int newton_iterations() const { return newton_iterations_; }

  private:
    PlateMeasurement measure(double pressure, unsigned int n_line_points);

    const PlateBendingBenchmark &benchmark_;
    std::unique_ptr<coupling::HybridProblem> problem_;
    std::unique_ptr<coupling::HybridStaticSolver> solver_;
    std::vector<PlateMeasurement> measurements_;
    double setup_seconds_ = 0, solve_seconds_ = 0;
    unsigned int newton_iterations_ = 0;
  };
} // namespace dsemfem
