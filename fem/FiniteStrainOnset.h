// Elastic stability along the geometrically nonlinear equilibrium path: the like-for-like FEM
// reference for an onset found on the (geometrically nonlinear) DSEM lattice.
//
// Total-Lagrangian Saint Venant-Kirchhoff solid (S = lambda tr(E) I + 2 mu E, E = (F^T F - I)/2)
// on the problem's mesh and FE space, full Gauss integration (no B-bar). Equilibrium at a
// (pseudo-)time t of the scene's prescribed displacements by Newton from the
// last equilibrium; the onset is the first t at which the tangent at equilibrium loses positive
// definiteness (a supernodal Cholesky of the free DoFs succeeds; the count of negative
// eigenvalues from the inertia of an LDL^T, Sylvester's law), marched and
// then bisected. The linearised analogue -- K(t) = K0 + t (K(t1) - K0) / t1 from the
// equilibrium at a small t1, the initial-stress and initial-displacement terms linear in t
// there -- is the same discretisation's linear buckling load, so the ratio of the two isolates
// the prebuckling nonlinearity.
//
// Serial (one MPI rank), elastic materials, meshes without hanging nodes.
#pragma once

#include "fem/RegionSelection.h"
#include "fem/SolidMechanicsProblem.h"

#include <deal.II/base/tensor.h>
#include <deal.II/lac/vector.h>

#include <Eigen/SparseCore>

#include <functional>

namespace fem
{
  class FiniteStrainOnset
  {
  public:
    struct Onset
    {
      double time = 0;       // last t with a positive definite tangent
      double bracket = 0;    // (first t without) - time, relative to time
      unsigned int n_solves = 0; // equilibria computed
    };

    // problem: set up, unloaded. Throws dsem::InputError for a plastic material or more than
    // one MPI rank.
    explicit FiniteStrainOnset(SolidMechanicsProblem &problem);

    // Newton from the current state to equilibrium at t (load increments halved up to 8 times
    // when Newton does not converge). Throws dsem::RunFailure when it cannot get there.
    void equilibrate(double t);
    double time() const { return time_; }
    const dealii::Vector<double> &solution() const { return u_; }
    // Negative eigenvalues of the free-DoF tangent at the current state.
    unsigned int n_negative_eigenvalues() const;
    bool tangent_positive_definite() const;
    // Internal force summed over the region's DoFs at the current state (the reaction there).
    dealii::Tensor<1, 3> reaction(const RegionSelection &region) const;

    // Called after every equilibrium of find_onset: its time, whether the tangent there is
    // positive definite, and the bracket so far (0 where a side is not known yet).
    using Progress = std::function<void(double t, bool positive_definite, double below, double above)>;
    void set_progress(Progress progress) { progress_ = std::move(progress); }

    // Marches from first x t_guess in steps of step x t_guess until the tangent at equilibrium
    // is indefinite (at most 40 steps), then bisects n_bisections times. Leaves the state at the
    // onset's time.
    Onset find_onset(double t_guess, double first, double step, unsigned int n_bisections);
    // Linear buckling time of the same discretisation (t1: the small time of the
    // linearisation, t_max: the end of the bisected interval). Leaves the state at t1.
    Onset linearised_onset(double t1, double t_max, unsigned int n_bisections);

  private:
    using SparseMatrix = Eigen::SparseMatrix<double>;
    // Internal force (all DoFs) and, if tangent, the tangent with constrained rows and columns
    // replaced by the identity.
    void assemble(const dealii::Vector<double> &u, dealii::Vector<double> &internal_force,
                  SparseMatrix *tangent) const;
    static unsigned int n_negative(const SparseMatrix &k);
    static bool positive_definite(const SparseMatrix &k);
    // One Newton solve at fixed prescribed values; false when it does not converge. On
    // convergence `definite` tells whether the tangent at the equilibrium is positive definite.
    bool newton(dealii::Vector<double> &u, bool &definite) const;

    SolidMechanicsProblem &problem_;
    double lambda_ = 0, mu_ = 0;
    std::vector<bool> constrained_;
    dealii::Vector<double> u_;
    double time_ = 0;
    bool definite_ = true; // the tangent at the last equilibrium is positive definite
    unsigned int n_solves_ = 0;
    Progress progress_;
  };
} // namespace fem
