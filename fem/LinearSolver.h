// The linear solves of the FEM: a sparse direct solver (Trilinos Amesos with MUMPS, parallel) by
// default, or conjugate gradients with smoothed-aggregation AMG (Trilinos ML) whose near-null
// space holds all six rigid-body modes -- the three rotations matter for thin plates, where
// translations alone give a slow AMG.
#pragma once

#include "fem/FemSettings.h"

#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace fem
{
  class SolidMechanicsProblem;

  class LinearSolver
  {
  public:
    using VectorType = dealii::TrilinosWrappers::MPI::Vector;
    using MatrixType = dealii::TrilinosWrappers::SparseMatrix;

    // The solve did not succeed (singular matrix, no CG convergence); callers decide whether
    // to cut the step back or to stop.
    class Failure : public std::runtime_error
    {
    public:
      using std::runtime_error::runtime_error;
    };

    // rotations = false keeps ML's default near-null space (translations only), for comparison.
    explicit LinearSolver(const SolidMechanicsProblem &problem, bool rotations = true);

    // Solves A x = b. Returns the number of iterations (1 for the direct solver).
    unsigned int solve(const MatrixType &matrix, VectorType &x, const VectorType &b);

    FemSettings::LinearSolver type() const { return type_; }
    unsigned int last_iterations() const { return last_iterations_; }
    static const char *direct_package() { return "Amesos_Mumps"; }

  private:
    FemSettings::LinearSolver type_;
    double tolerance_;
    unsigned int degree_;
    bool rotations_;
    unsigned int last_iterations_ = 0;
    std::vector<std::vector<bool>> translation_modes_; // per component: which owned DoFs move
    std::vector<double> rigid_body_modes_; // n_owned x 6, column-major (ML's layout)
  };
} // namespace fem
