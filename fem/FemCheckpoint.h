// Checkpoints of static FEM runs (HDF5, through dsem::CheckpointFile): the converged state after
// a load step -- solution, residual (the reactions), the quadrature-point history (plastic
// strain, equivalent plastic strain and stress at every point), the plastic dissipation and the
// static solver's work accounting -- with a fingerprint of the discretisation and the model.
// One MPI rank in this version (the vectors and cells are stored in the rank's own order).
#pragma once

#include "fem/SolidMechanicsProblem.h"
#include "fem/StaticSolver.h"

#include <filesystem>
#include <string>
#include <vector>

namespace fem
{
  class FemCheckpoint
  {
  public:
    struct Content
    {
      double time = 0;
      std::size_t step = 0;
      std::vector<double> solution, residual, previous_internal_force;
      std::vector<double> point_history; // per locally owned cell and point: eps_p (6), alpha, sigma (6)
      double plastic_dissipation = 0;
      StaticSolver::History solver;
    };

    // What a checkpoint must match: mesh, element, DoFs, material, supports and loads (not the end
    // time or the number of load steps: a restart may run further).
    static std::string fingerprint(const SolidMechanicsProblem &problem);

    static void write(const std::filesystem::path &file, const SolidMechanicsProblem &problem,
                      const StaticSolver &solver, std::size_t step);
    // Reads and checks (format, fingerprint, sizes); throws dsem::InputError naming --restart.
    static Content read(const std::filesystem::path &file, const SolidMechanicsProblem &problem);
    // Puts a checkpoint's state into the problem and the solver.
    static void restore(const Content &content, SolidMechanicsProblem &problem, StaticSolver &solver);
  };
} // namespace fem
