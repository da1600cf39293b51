// Linear (bifurcation) buckling of an elastic body about a prestressed reference state.
//
// 1. Prestress: the linear elastic static solution at the reference load -- the scene's loads
//    and prescribed displacements at pseudo-time reference_time -- through StaticSolver (for an
//    elastic material Newton is one linear solve plus a converged check). Its stresses are the
//    committed stresses of the problem.
// 2. Matrices: elastic stiffness K and geometric stiffness K_sigma of that prestress, both
//    condensed with the homogeneous constraints: constrained rows and columns are zero, K keeps
//    a positive diagonal there and K_sigma a zero one.
// 3. Eigenproblem K phi = lambda (-K_sigma) phi for the lowest positive factors lambda. K is
//    symmetric positive definite and K_sigma indefinite, so it is solved in the "buckling" form
//    (-K_sigma) phi = theta K phi, theta = 1/lambda, with K as the inner-product matrix: the
//    wanted modes are the largest positive theta, well separated from the cluster of high modes
//    at theta -> 0. Parallel ARPACK (deal.II PArpackSolver, symmetric Lanczos, mode 2:
//    OP = K^-1 (-K_sigma), largest |theta|) with K factorised once by MUMPS (Trilinos Amesos).
//    Constrained DoFs have theta = 0 exactly (zero row of K_sigma), i.e. lambda = infinity, so
//    they can never show up among the positive factors; negative theta (loads whose reverse
//    buckles the body) are not reported.
//
// Buckling load = lambda x reference load; mode shapes are scaled to max |u_i| = 1 with the
// entry of largest magnitude positive (the sign of a mode is arbitrary).
#pragma once

#include "fem/FemSettings.h"
#include "fem/SolidMechanicsProblem.h"
#include "fem/StaticSolver.h"

#include <filesystem>
#include <string>
#include <vector>

namespace fem
{
  class LinearBuckling
  {
  public:
    using VectorType = SolidMechanicsProblem::VectorType;
    using MatrixType = SolidMechanicsProblem::MatrixType;

    struct Mode
    {
      double factor = 0;   // lambda
      double residual = 0; // ||K phi + lambda K_sigma phi|| / ||K phi||
      VectorType shape;    // owned entries
    };

    // problem: set up, unloaded. Throws dsem::InputError if its material is plastic (a linear
    // buckling analysis needs a linear elastic prestress) or a setting is out of range (also
    // more modes than the mesh can give).
    LinearBuckling(SolidMechanicsProblem &problem, const FemSettings::Buckling &settings);

    // Static solve from the unloaded state to the reference time; the state at the reference
    // load is committed (solution, stresses, reactions). Throws dsem::RunFailure if it fails.
    StaticSolver::StepReport compute_prestress();
    double prestress_work() const { return prestress_work_; }

    // Assembles K and K_sigma of the committed stresses and solves the eigenproblem. Throws
    // dsem::RunFailure when K cannot be factorised (missing supports) or ARPACK does not converge.
    void solve();
    // The lowest positive factors, ascending: n_modes of them, or fewer when the reference load
    // does not produce that many among the largest |theta| computed (none: nothing buckles).
    const std::vector<Mode> &modes() const { return modes_; }
    // Eigenvalues of the last ARPACK call that were not buckling modes: theta <= 1e-10 of
    // max_i |K_sigma,ii| / K_ii (zero up to round-off, or negative: the reversed load buckles).
    unsigned int n_nonpositive() const { return n_nonpositive_; }
    // Which end of the spectrum gave the modes: "largest magnitude" or "largest algebraic".
    const std::string &selection() const { return selection_; }
    // Lanczos vectors of the last ARPACK call.
    unsigned int n_arnoldi_vectors() const { return n_arnoldi_vectors_; }
    double assembly_seconds() const { return assembly_seconds_; }
    double factorization_seconds() const { return factorization_seconds_; }
    double eigensolver_seconds() const { return eigensolver_seconds_; }

    // directory/name.xdmf indexing directory/name_mesh.h5 and one name_NNNNNN.h5 per mode: the
    // vector field "mode_shape"; the XDMF time of mode k (1-based) is k.
    void write_modes(const std::filesystem::path &directory, const std::string &name) const;

  private:
    SolidMechanicsProblem &problem_;
    FemSettings::Buckling settings_;
    std::vector<Mode> modes_;
    unsigned int n_nonpositive_ = 0;
    unsigned int n_arnoldi_vectors_ = 0;
    std::string selection_;
    double prestress_work_ = 0;
    double assembly_seconds_ = 0;
    double factorization_seconds_ = 0;
    double eigensolver_seconds_ = 0;
    bool has_prestress_ = false;
  };
} // namespace fem
