// Explicit dynamics of a HybridProblem by the bridging-domain scheme (DESIGN §5), with m lattice
// steps per FE step (subcycling). Linear elastic FE (assembled weighted stiffness, weighted
// lumped mass); the lattice linearised or nonlinear, with weighted sphere masses.
//
// One FE step t_n -> t_n + dt_F (central differences, half-step velocities):
//   FE trial:  v_F = v_F^{n-1/2} + dt_F M_F^-1 (f_ext(t_n) - K_F u_F^n), constant over the step
//   m lattice substeps of dt_D = dt_F / m, each: free update v_D += dt_D M_D^-1 (f_D(u_D) + f_ext);
//              then the tied spheres' velocity is made equal to G v_F by impulses on both sides: with the
//              violation g = v_D,tied - G v_F solve A Lambda = g, A = G M_F^-1 G^T + M_D,tied^-1
//              (the full matrix, no row-sum lumping, applied through the Woodbury identity with
//              B = M_F + G^T M_D G on the tied FE DoFs, factorised once), v_F += M_F^-1 G^T Lambda,
//              v_D,tied -= M_D^-1 Lambda; then u_D += dt_D v_D and the FE displacement advances by
//              dt_D v_F too.
// So u_D,tied = G u_F holds after every substep to round-off (no drift), whatever m, and the FE
// forces are evaluated once per FE step. With m = 1 this is the classic bridging-domain velocity
// correction.
//
// Stable steps from rigorous Gershgorin bounds on the weighted systems,
// omega^2 <= max_i sum_j |K_ij| / m_i: dt_D = safety 2 / omega_D, dt_F = m dt_D, refused when above
// safety 2 / omega_F.
//
// All state lives on rank 0 (full FE vectors); the FE set-up (stiffness, mass, ties) is
// distributed. Collective calls: the constructor and sync_fem_solution().
#pragma once

#include "coupling/HybridProblem.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>

#include <functional>
#include <memory>
#include <vector>

namespace coupling
{
  class HybridDynamics
  {
  public:
    struct Energies
    {
      double kinetic_fem = 0, strain_fem = 0, kinetic_dsem = 0, strain_dsem = 0;
      double external_work = 0; // work of the loads (held over each FE step / lattice substep)
      double total() const { return kinetic_fem + strain_fem + kinetic_dsem + strain_dsem; }
      // Zero for exact conservation: total - work - initial total.
      double balance(double initial) const { return total() - external_work - initial; }
    };

    // subcycles m >= 1. Throws dsem::InputError (Coupling/subcycles) when dt_F = m dt_D exceeds
    // the FE's stable step.
    HybridDynamics(HybridProblem &problem, bool linearised_lattice, unsigned int subcycles, double safety = 0.9);
    ~HybridDynamics();

    double fem_time_step() const { return dt_fem_; }
    double dsem_time_step() const { return dt_fem_ / subcycles_; }
    double fem_stable_step() const { return fem_stable_; }   // 2 / omega_F bound
    double dsem_stable_step() const { return dsem_stable_; } // 2 / omega_D bound
    unsigned int subcycles() const { return subcycles_; }
    std::size_t n_tied() const { return problem_.tied_spheres().size(); }

    // Root: initial displacement and velocity (full FE vectors, lattice fields). The tied spheres
    // are set from the FE. Default: rest.
    void set_initial_state(const std::vector<double> &u_fem, const std::vector<double> &v_fem,
                           const dsem::VectorField &u_dsem, const dsem::VectorField &v_dsem);
    // One FE step. Collective (the FE loads are assembled distributed), computed on root. Loads
    // (weighted pressures, body force) are held over each FE step / lattice substep; supports
    // are held fixed (no moving supports in this version).
    void advance();
    double time() const { return time_; }

    // Energies at energy_time() (one FE step behind time(): the velocity at t_n is the mean of the
    // half-step velocities around it). energy_in: the part whose FE DoFs / sphere centres satisfy
    // `inside` (kinetic plus u_i (K u)_i / 2 per DoF, which sums to the strain energy).
    double energy_time() const { return energy_time_; }
    const Energies &energies() const { return energies_; }
    double energy_in(const std::function<bool(const std::array<double, 3> &)> &inside) const;
    // max |u_D,tied - G u_F| over the tied spheres (root).
    double constraint_violation() const;

    // Everything advance() carries from one FE step to the next, on root (checkpoints): time,
    // whether the leapfrog start is done, FE displacement and half-step velocity, the lattice's
    // displacement and substep velocity, the work of the loads and the energies of the last step.
    struct State
    {
      double time = 0, energy_time = 0, external_work = 0;
      bool started = false;
      std::vector<double> u_fem, v_fem;
      dsem::VectorField u_dsem, v_dsem;
      std::vector<double> fem_kinetic, fem_strain, dsem_kinetic, dsem_strain;
      Energies energies;
    };
    State state() const;
    // Root: continue from a state of this problem (sizes checked by the caller). Other ranks:
    // only the time (they keep it for the collective FE loads).
    void restore(const State &state);

    const std::vector<double> &fem_displacement() const { return u_fem_; }
    const std::vector<double> &fem_velocity() const { return v_fem_; }
    const std::vector<std::array<double, 3>> &fem_points() const { return fem_points_; }
    // Collective: copies the root FE displacement into the distributed FE solution (output).
    void sync_fem_solution();

  private:
    // Lattice force f = -dW/du into f (3 s + c) and its energy.
    double lattice_force(const dsem::VectorField &u, std::vector<double> &f) const;

    HybridProblem &problem_;
    bool linearised_;
    unsigned int subcycles_;
    double dt_fem_ = 0, fem_stable_ = 0, dsem_stable_ = 0;
    double time_ = 0, energy_time_ = 0;
    bool started_ = false;

    Eigen::SparseMatrix<double> K_fem_, K_dsem_, G_tied_; // G_tied_: tie rows x tied FE DoFs (compact)
    Eigen::VectorXd m_tied_;                              // lattice mass per tie row
    std::vector<double> m_fem_, m_dsem_;                  // per DoF (FE), per sphere (lattice)
    std::vector<long> fem_free_;                          // FE DoF -> column of G_free_ or -1
    std::vector<std::uint8_t> fem_active_;                // DoF has mass (outside the core)
    std::vector<std::size_t> tied_fem_dofs_;              // free FE DoFs in some tie row
    std::vector<std::uint8_t> is_tied_fem_;
    std::vector<std::array<double, 3>> fem_points_;
    std::unique_ptr<Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>>> B_; // M_F + G^T M_D G

    std::vector<double> u_fem_, v_fem_;       // u^n, v^{n-1/2} (before advance) / v^{n+1/2} (after)
    dsem::VectorField v_dsem_;                 // velocity of the last lattice substep
    // Per-DoF energy parts at energy_time_ (FE: 2 entries per DoF kinetic, strain; lattice per DoF).
    std::vector<double> fem_kinetic_, fem_strain_, dsem_kinetic_, dsem_strain_;
    Energies energies_;
    double external_work_ = 0;
  };
} // namespace coupling
