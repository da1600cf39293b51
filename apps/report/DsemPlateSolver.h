// The DSEM side of the plate-bending report: the scene's plate as a sphere lattice with the
// scene's DSEM settings (one report variant), solved through the load steps by the static
// Newton solver, measured at the comparison loads in the way PlateMeasurement defines:
// lines through the sphere columns of the top layer, the section force between sphere layers,
// support reactions, plastic sphere columns.
#pragma once

#include "apps/report/PlateBendingBenchmark.h"
#include "apps/report/PlateMeasurement.h"
#include "dsem/io/RunFolder.h"
#include "dsem/system/DsemSettings.h"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace dsem
{
  class DsemSystem;
}

namespace dsemfem
{
  class Scene;

  class DsemPlateSolver
  {
  public:
    // Builds the lattice; throws dsem::InputError (also for a model the settings refuse).
    DsemPlateSolver(const Scene &scene, const PlateBendingBenchmark &benchmark);
    ~DsemPlateSolver();

    std::size_t n_spheres() const;
    unsigned int n_layers() const;
    double radius() const;
    const dsem::DsemSettings &settings() const;
    // Fraction of spheres with fewer than the 18 interior bonds (boundary spheres).
    double boundary_fraction() const;

    // Every load step, a measurement at each comparison load; sphere fields (XDMF) into
    // fields_directory/name.xdmf when it is not empty. Throws dsem::RunFailure when a step does
    // not converge; the measurements taken before stay available.
    void solve(dsem::RunFolder &folder, const std::filesystem::path &fields_directory, const std::string &name);

    const std::vector<PlateMeasurement> &measurements() const { return measurements_; }
    double setup_seconds() const { return setup_seconds_; }
    double solve_seconds() const { return solve_seconds_; }
    unsigned int newton_iterations() const { return newton_iterations_; }

  private:
    const PlateBendingBenchmark &benchmark_;
    std::unique_ptr<dsem::DsemSystem> system_;
    std::vector<PlateMeasurement> measurements_;
    double setup_seconds_ = 0, solve_seconds_ = 0;
    unsigned int newton_iterations_ = 0;
  };
} // namespace dsemfem
