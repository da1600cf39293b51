// An explicit dynamic DSEM run on several MPI ranks (MPI_COMM_WORLD): the lattice is split into
// slabs of whole planes (SlabDecomposition) and each rank holds only its slab and the border of
// SlabDecomposition::margin planes — displacements, velocities, forces, masses, stiffness codes —
// so that memory per rank scales with 1 / ranks.
//
// A step is the one of ExplicitIntegrator (leapfrog: drift, forces, kick with damping and
// supports) on the owned spheres: after the drift each rank sends its outermost owned planes of
// displacement to its neighbours (their ghost planes), computes the forces of every bond and cell
// touching an owned sphere (those between owned and ghost spheres on both sides, so forces are
// never exchanged) and kicks its owned spheres. Energies count each bond and cell once, on the
// rank that stores it (CubicLattice: a bond at its first sphere, a cell at its lower corner);
// the per-rank sums are gathered and added in rank order, so every rank gets the same,
// reproducible totals and takes the same decisions (instability stop).
//
// Rank 0 writes the run folder: history.csv from reduced values, fields gathered to it.
// Scope: elastic lattices (objective or classic springs; every boundary rule; stiffness regions;
// pre-existing cracks),
// constraints (fixed, displacement, velocity), loads (pressures, region forces, body force),
// initial velocities, every damping (none, rayleigh, cundall, adaptive). check_supported()
// refuses the rest.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/integrators/EnergyBalance.h"
#include "dsem/io/RunFolder.h"
#include "dsem/model/Model.h"
#include "dsem/parallel/SlabDecomposition.h"
#include "dsem/parallel/SlabLattice.h"
#include "dsem/system/DsemSettings.h"

#include <nlohmann/json.hpp>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace dsem
{
  class DistributedExplicitSolver
  {
  public:
    // Throws dsem::InputError naming the first scene feature that runs on one MPI rank only.
    static void check_supported(const Model &model, const DsemSettings &settings);

    // Collective over MPI_COMM_WORLD. Throws dsem::InputError (the same on every rank) for bad
    // input: unsupported features, more ranks than lattice planes, a time step above the bound,
    // regions without spheres.
    DistributedExplicitSolver(const Model &model, const DsemSettings &settings);
    ~DistributedExplicitSolver();
    DistributedExplicitSolver(const DistributedExplicitSolver &) = delete; // constraints point into model_
    DistributedExplicitSolver &operator=(const DistributedExplicitSolver &) = delete;

    // Collective. Runs to the end time; rank 0 writes fields and history and fills `summary`.
    // Throws dsem::RunFailure on every rank when the integration becomes unstable.
    void run(RunFolder &folder, nlohmann::json &summary);

    // The integration alone, without output (benchmarks; run() calls them too). Collective:
    // initialize() starts at t = 0 from the scene's initial conditions, step() advances one step.
    void initialize();
    void step();
    const EnergyBalance &energies() const { return energies_; }
    std::size_t n_spheres() const
    {
      return static_cast<std::size_t>(n_global_[0]) * n_global_[1] * n_global_[2];
    }

    const SlabDecomposition &decomposition() const { return *decomposition_; }
    double time_step() const { return time_step_; }
    double time_step_bound() const { return time_step_bound_; }

  private:
    struct DofConstraint
    {
      std::size_t dof; // 3 s + component, s local
      Constraint::Type type;
      const TimeFunction *value; // fixed: nullptr
    };
    struct PressureSet
    {
      std::vector<std::size_t> spheres; // owned, local
      std::vector<double> area;
      int axis;
      double outward;
      const TimeFunction *value;
    };
    struct ForceSet
    {
      std::vector<std::size_t> spheres; // owned, local
      std::size_t n_global;
      const std::array<TimeFunction, 3> *value;
    };
    struct NamedSet
    {
      std::string name;
      std::vector<std::size_t> spheres; // owned, local
      std::size_t n_global;
    };
    // A lattice that computes the energy of the bonds and cells stored on border planes, to take
    // it off this rank's sum: `map` gives the local sphere of each of its spheres.
    struct Correction
    {
      std::unique_ptr<SlabLattice> slab;
      std::vector<std::size_t> map;
      VectorField u, f;
    };

    // Owned spheres of a region (local indices) and their number on all ranks; an empty region
    // is an InputError naming `parameter` (collective).
    std::vector<std::size_t> select(const Region &region, const std::string &parameter, std::size_t &n_global) const;
    CubicLattice::Point reference_position(std::size_t local) const;
    // DsemSystem's refinements of the stiffness (seed, calibrated, stiffness regions) for a slab.
    SlabLattice::Refine refine();
    // Cracks: no bond crosses one (positions of the whole lattice); a crack that cuts nothing is
    // an InputError (collective).
    CubicLattice::Point position(const CubicLattice::Index3 &global_grid) const;
    SlabLattice::BondFilter bond_filter() const;
    void check_cracks() const;
    std::unique_ptr<Correction> make_correction(int first_storage, int end_storage, int first, int end);
    void build_masses();
    void build_constraints();
    void build_loads();
    double omega_max_bound() const;

    void exchange_ghosts(VectorField &field) const;
    // Internal forces at u_ (ghosts exchanged first) and this rank's strain energy; f_ext_.
    double compute_forces();
    void external_force(double t, VectorField &f) const;
    // The free pass and the supports of a kick (ExplicitIntegrator::kick); per-rank sums.
    struct KickSums
    {
      double work = 0, dissipation = 0, kinetic = 0, kinetic_staggered = 0, kinetic_constrained = 0;
      double pending_work = 0; // the half of the load work the next drift counts (instability check)
    };
    template <Damping damping>
    void kick_free(double c_adaptive, KickSums &sums);
    KickSums kick();
    void check_stability() const;
    // Sum over ranks in rank order (identical on every rank).
    std::vector<double> sum_over_ranks(const std::vector<double> &values) const;
    std::array<double, 3> reaction(const NamedSet &set) const;
    std::array<double, 3> mean_displacement(const NamedSet &set) const;
    VectorField velocity() const;

    Model model_;
    DsemSettings settings_;
    std::unique_ptr<SlabDecomposition> decomposition_;
    CubicLattice::Index3 n_global_{};
    double spacing_ = 0;
    CubicLattice::Point first_centre_{};
    SpringConstants interior_;
    std::vector<std::array<double, 2>> layer_factors_; // from the refinements (summary)
    std::array<double, 4> class_factors_{{1, 1, 1, 1}};
    std::unique_ptr<SlabLattice> slab_;
    std::unique_ptr<Correction> lower_correction_, upper_correction_;
    std::vector<std::size_t> owned_;        // local indices of the owned spheres
    // The same as contiguous ranges [first, second) of local indices (one for slabs along z), for
    // the loops of every step.
    std::vector<std::pair<std::size_t, std::size_t>> owned_ranges_;
    std::vector<std::uint8_t> owned_flags_; // per local sphere
    // Local spheres of the planes sent to and received from the neighbours (empty without one).
    std::vector<std::size_t> bottom_owned_plane_, top_owned_plane_, lower_ghost_plane_, upper_ghost_plane_;
    mutable std::vector<double> send_buffer_, receive_buffer_;
    std::vector<double> mass_, inv_mass_, volume_;
    std::vector<DofConstraint> constraints_;
    std::vector<std::uint8_t> constrained_; // per local dof
    std::vector<PressureSet> pressures_;
    std::vector<ForceSet> forces_;
    std::vector<NamedSet> probes_, reactions_;
    bool has_loads_ = false, keeps_old_force_ = false;
    double time_step_bound_ = 0, time_step_ = 0;

    // Integration state.
    double dt_ = 0, time_ = 0;
    std::size_t n_steps_ = 0;
    VectorField u_, v_, f_int_, f_ext_, f_int_old_;
    std::vector<double> reaction_, v_constrained_old_;
    EnergyBalance energies_;
    double kinetic_free_ = 0;
    double pending_work_ = 0; // as ExplicitIntegrator: load work of the last kick not yet counted
    double drift_work_ = 0; // this rank's drift half of the step's work (summed with the kick's)
  };
} // namespace dsem
