// Static equilibrium of a HybridProblem by one monolithic solve with the ties eliminated
// (slave elimination): the unknowns are the free FE DoFs (outside the switched-off core) and the
// free lattice DoFs (core spheres); a tied sphere's displacement is G u_F. With the reduced map
// P (u_F, u_D) = P q + prescribed part, the total energy Pi(q) = Pi_F + Pi_D - work has the
// gradient g = P^T (r_F, r_D) and the Hessian P^T diag(K_F, K_D) P, which is symmetric positive
// definite once the supports remove the rigid motions: one sparse Cholesky (CHOLMOD) on rank 0.
// Why monolithic and not a partitioned (Schwarz) iteration: see docs/coupling.md.
//
// Small-strain FE, linear elastic or J2 (then the FE's consistent tangent is reassembled and the
// coupled matrix refactorised every iteration, and the FE history is committed on convergence).
// The lattice is either linearised at the reference (the exact small-strain partner of the linear
// FE: the patch test is then exact; elastic only) or the objective lattice with its geometric
// nonlinearity and optional J2 (per-sphere return mapping), iterated with its reference elastic
// tangent (modified Newton on the lattice part).
#pragma once

#include "coupling/HybridProblem.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>

#include <memory>
#include <vector>

namespace coupling
{
  class HybridStaticSolver
  {
  public:
    enum class Lattice
    {
      linearised,
      nonlinear
    };

    struct Report
    {
      bool converged = false;
      unsigned int iterations = 0;    // linear solves
      double residual = 0;            // ||g|| / force scale at the end
      double force_scale = 0;         // max(||f_ext||, ||f_int||), reactions included
      std::vector<double> history;    // relative residual before each solve and at the end
    };

    // The coupled residual at the current state (collective; vectors on root only).
    struct Residual
    {
      std::vector<double> reduced;  // g, one entry per unknown
      std::vector<double> fem_full; // r_F + G^T r_D over all FE DoFs (reactions at supports)
      std::vector<double> dsem_full; // r_D over all lattice DoFs (3 s + c)
      double norm = 0;              // ||g||_2
      double max_entry = 0;         // ||g||_inf
      double force_scale = 0;
    };

    HybridStaticSolver(HybridProblem &problem, Lattice lattice);
    ~HybridStaticSolver();

    // Equilibrium at load time t from the current state; commits it (FE solution, residual for
    // the reactions, time; lattice displacement on root). Throws dsem::RunFailure when it does not
    // converge within the settings' iterations.
    Report solve(double t);
    // Sets the prescribed values at t (FE supports, lattice supports, ties) and evaluates g.
    Residual residual(double t);

    // Root: resistance minus load per lattice DoF at the last converged state; its entries at
    // supported, untied DoFs are the lattice's support reactions.
    const std::vector<double> &lattice_residual() const { return lattice_residual_; }
    // Root: the lattice's support reaction summed over `spheres` (supported, untied DoFs only).
    std::array<double, 3> lattice_reaction(const std::vector<std::size_t> &spheres) const;

    std::size_t n_unknowns() const { return n_unknowns_; }
    std::size_t n_fem_unknowns() const { return n_fem_unknowns_; }
    // FE DoFs that are no unknowns because only switched-off (core) cells touch them.
    std::size_t n_inactive_fem_dofs() const { return n_inactive_; }
    Lattice lattice() const { return lattice_; }

    bool is_plastic() const { return fem_plastic_ || dsem_plastic_; }
    // Root: the lattice's committed plastic state (empty without plasticity).
    const dsem::LatticeState &lattice_state() const { return committed_; }
    // Checkpoints: the lattice's committed state and residual of a converged step (root; the FE
    // state and the lattice displacement live in the problem). Nothing else carries over between
    // load steps: the factorisation is the reference one, or rebuilt at every iteration (J2 FE).
    void restore(const dsem::LatticeState &committed, const std::vector<double> &lattice_residual);

  private:
    void build_reduced_system();
    // Root: factorises P^T diag(K_fem, K_D) P.
    bool factorize(const Eigen::SparseMatrix<double> &K_fem);

    HybridProblem &problem_;
    Lattice lattice_;
    std::size_t n_unknowns_ = 0, n_fem_unknowns_ = 0, n_inactive_ = 0;
    // Root only: DoF -> unknown (or -1), the lattice tangent at the reference, the factorisation.
    std::vector<long> fem_unknown_, dsem_unknown_;
    Eigen::SparseMatrix<double> dsem_tangent_, P_;
    std::vector<double> lattice_residual_;
    // J2 plasticity: the FE's quadrature-point history lives in the FE problem; the lattice's
    // committed and trial states here (root).
    bool fem_plastic_ = false, dsem_plastic_ = false;
    dsem::LatticeState committed_, trial_;
    std::unique_ptr<Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>>> cholesky_;
  };
} // namespace coupling
