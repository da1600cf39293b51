// Equilibrium of a DsemSystem at a load level by Newton's method on the assembled sparse tangent
// (supernodal Cholesky from CHOLMOD; LDL^T to diagnose an indefinite tangent), with a line
// search. Constrained components are eliminated. With plasticity every iteration starts the return
// mapping from the last converged (committed) state, which solve() commits on convergence; the
// tangent is exact for spring plasticity (yielding springs keep only their geometric stiffness);
// for j2 the lattice tangent is elastic, so the Newton step is solved by GMRES on finite
// differences of the residual (Newton-Krylov) with the factorised elastic tangent as
// preconditioner.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/system/DsemSystem.h"

#include <Eigen/CholmodSupport>

#include <array>
#include <vector>

namespace dsem
{
  class StaticNewtonSolver
  {
  public:
    struct Report
    {
      unsigned int iterations = 0;
      double residual = 0;       // net force norm on free dofs at the end
      double force_scale = 0;    // max(|applied forces|, |support reactions|)
      std::vector<double> history; // residual after each iteration (first: before any)
      double plastic_work = 0;     // of this load step
      double strain_energy = 0;    // at convergence
      bool round_off_limited = false; // stopped at the round-off floor above the tolerance
    };

    explicit StaticNewtonSolver(DsemSystem &system);

    // Solves at load time t starting from u (updated in place) and commits the plastic state.
    // Throws dsem::RunFailure when the tangent is singular or indefinite or Newton does not
    // converge.
    Report solve(double t, VectorField &u);

    // Bonds that meet the fracture criterion at u (with the committed state).
    std::vector<std::pair<std::size_t, int>> fracture_candidates(const VectorField &u) const;

    // Sum of support reactions -(f_int + f_ext) on the constrained components of `spheres`.
    std::array<double, 3> reaction(double t, const VectorField &u, const std::vector<std::size_t> &spheres) const;
    // Internal force at u with the committed state.
    void internal_force(const VectorField &u, VectorField &f) const;

    const LatticeState &state() const { return committed_; }

  private:
    double residual(double t, const VectorField &u, std::vector<double> &r_free, double &scale);
    // Inexact Newton-Krylov step for tangents that are not exact (j2): GMRES on finite
    // differences of the residual, preconditioned by the factorised lattice tangent.
    Eigen::VectorXd krylov_step(double t, const VectorField &u, const Eigen::VectorXd &r,
                                const Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> &cholesky,
                                const Eigen::VectorXd &guess);

    DsemSystem &system_;
    LatticeState committed_, trial_;
    DsemSystem::ForceResult last_;
    std::vector<long> free_index_; // dof -> free index or -1
    std::size_t n_free_ = 0;
  };
} // namespace dsem
