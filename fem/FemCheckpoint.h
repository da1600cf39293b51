// Checkpoints of FEM runs (HDF5, through dsem::CheckpointFile), with a fingerprint of the
// discretisation and the model:
//  - static runs: the converged state after a load step -- solution, residual (the reactions),
//    the quadrature-point history (plastic strain, equivalent plastic strain and stress at every
//    point), the plastic dissipation and the static solver's work accounting;
//  - explicit runs: the same problem state plus velocity, acceleration, the step's internal and
//    external forces, the energy sums and the step count (ExplicitDynamics::State).
// The FE state is stored cell by cell in the order of the cells' CellIds (values at each cell's
// DoFs, the cell's point history), gathered on rank 0 for writing and found again by CellId on
// reading: a checkpoint does not depend on the number of MPI ranks or the DoF numbering. Every
// function is collective; rank 0 alone opens the file, and its errors are thrown on every rank.
// The problem-state pieces are public so that hybrid checkpoints (coupling/) store their FE side
// the same way.
#pragma once

#include "fem/ExplicitDynamics.h"
#include "fem/SolidMechanicsProblem.h"
#include "fem/StaticSolver.h"

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace dsem
{
  class CheckpointFile;
  struct Analysis;
} // namespace dsem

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
      ExplicitDynamics::State dynamics; // explicit runs
      double time_step = 0;             // explicit runs
      std::vector<double> run;          // the runner's statistics over the steps so far (explicit runs)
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

    // Explicit runs (another format: a static checkpoint is refused by an explicit scene and the
    // reverse). The fingerprint adds density, Rayleigh damping and the time step; `run` is stored
    // as given.
    static void write(const std::filesystem::path &file, const SolidMechanicsProblem &problem,
                      const ExplicitDynamics &dynamics, const std::vector<double> &run);
    static Content read_explicit(const std::filesystem::path &file, const SolidMechanicsProblem &problem,
                                 double time_step);
    static void restore(const Content &content, SolidMechanicsProblem &problem, ExplicitDynamics &dynamics);

    // ---- pieces for checkpoints holding an FE problem among other state ----------------------
    // Collective; `file` is the open checkpoint on rank 0 and nullptr elsewhere.
    // Datasets cells, solution, residual and point_history (time and plastic dissipation are the
    // caller's scalars).
    static void write_problem(dsem::CheckpointFile *file, const SolidMechanicsProblem &problem);
    // Any vector given by its owned entries (in the order of the locally owned DoFs).
    static void write_owned(dsem::CheckpointFile *file, const SolidMechanicsProblem &problem, const std::string &name,
                            const std::vector<double> &owned);
    // Fills content.solution, residual (owned entries) and point_history (owned cells), checking
    // sizes and cells; throws dsem::InputError naming --restart on every rank.
    static void read_problem(const dsem::CheckpointFile *file, const SolidMechanicsProblem &problem, Content &content);
    static std::vector<double> read_owned(const dsem::CheckpointFile *file, const SolidMechanicsProblem &problem,
                                          const std::string &name);
    // Collective opening: rank 0 opens and checks (dsem::CheckpointFile::open); nullptr on the
    // other ranks. An InputError on rank 0 is thrown on every rank.
    static std::unique_ptr<dsem::CheckpointFile> open(const std::filesystem::path &file, const std::string &format,
                                                      const std::string &fingerprint, MPI_Comm communicator);
    // Runs `work` on rank 0 only; a dsem::InputError it throws there is thrown on every rank.
    static void on_root(MPI_Comm communicator, const std::function<void()> &work);
    // A dataset of n values (any number for n = 0) on every rank.
    static std::vector<double> read_scalars(const dsem::CheckpointFile *file, const SolidMechanicsProblem &problem,
                                            const std::string &name, std::size_t n);
    // Solution, residual, time, plastic dissipation and the history (committed = trial).
    static void restore_problem(const Content &content, SolidMechanicsProblem &problem);
    // Load step k of `analysis` (end time / load steps) that the checkpoint time t equals, 1 <= k
    // < load steps; otherwise dsem::InputError naming --restart and the steps.
    static std::size_t load_step_at(double t, const dsem::Analysis &analysis, const std::string &file);
  };
} // namespace fem
