// Equilibrium of a DsemSystem at a load level by Newton's method on the assembled sparse tangent
// (supernodal Cholesky from CHOLMOD; LDL^T to diagnose an indefinite tangent), with a
// backtracking line search. Constrained components are eliminated.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/system/DsemSystem.h"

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
    };

    explicit StaticNewtonSolver(const DsemSystem &system);

    // Solves at load time t starting from u (updated in place). Throws dsem::RunFailure when the
    // tangent is singular or indefinite or Newton does not converge.
    Report solve(double t, VectorField &u) const;

    // Sum of support reactions -(f_int + f_ext) on the constrained components of `spheres`.
    std::array<double, 3> reaction(double t, const VectorField &u, const std::vector<std::size_t> &spheres) const;

  private:
    double residual(double t, const VectorField &u, std::vector<double> &r_free, double &scale) const;

    const DsemSystem &system_;
    std::vector<long> free_index_; // dof -> free index or -1
    std::size_t n_free_ = 0;
  };
} // namespace dsem
