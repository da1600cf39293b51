// Incremental static equilibrium: Newton-Raphson with the consistent tangent, an optional
// backtracking line search, and load-step cut-back (halving) when Newton fails.
//
// One load step from the committed state at t_old to t_new: the first iteration is the
// tangent predictor with the prescribed-displacement increments imposed as inhomogeneous
// constraints (so a boundary jump does not start Newton from a spurious plastic state); later
// iterations correct with homogeneous constraints. Converged when the residual on free DoFs
// ||f_int - f_ext|| <= tol * max(||f_ext||, ||f_int||) (f_int over all DoFs carries the
// reactions, so displacement-driven steps have a force scale). The history is committed only
// after convergence; a failed attempt restores the start state.
#pragma once

#include "fem/LinearSolver.h"
#include "fem/SolidMechanicsProblem.h"

#include <functional>
#include <string>
#include <vector>

namespace fem
{
  class StaticSolver
  {
  public:
    using VectorType = SolidMechanicsProblem::VectorType;

    struct NewtonReport
    {
      bool converged = false;
      unsigned int n_iterations = 0;      // linear solves
      unsigned int n_line_search_cuts = 0;
      std::vector<double> residual_norms; // ||r_free|| / force scale, after each iteration
      double force_scale = 0;
      std::string failure; // why it did not converge
    };

    struct StepReport
    {
      double time = 0;
      unsigned int n_substeps = 0;
      unsigned int n_cutbacks = 0;
      unsigned int n_newton_iterations = 0;
    };

    explicit StaticSolver(SolidMechanicsProblem &problem);

    // The accounting carried from step to step (checkpoints).
    struct History
    {
      double external_work = 0;
      unsigned int total_iterations = 0;
      unsigned int total_cutbacks = 0;
      std::vector<double> previous_internal_force; // owned entries; empty before the first step
    };
    History history() const;
    void restore(const History &history);

    // One Newton solve from problem.time() to t_new without cut-back. On success the state at
    // t_new is committed (solution, history, residual, time); on failure nothing changes.
    NewtonReport solve_increment(double t_new);
    // Reaches t_target, halving the increment on failure (at most max cut-backs in a row).
    // Throws dsem::RunFailure with a diagnosis when that is not enough.
    StepReport advance_to(double t_target);
    const NewtonReport &last_report() const { return last_report_; }
    unsigned int total_newton_iterations() const { return total_iterations_; }
    unsigned int total_cutbacks() const { return total_cutbacks_; }
    // Work of the loads and supports, sum of (f_int,old + f_int,new)/2 . du over converged
    // increments (at equilibrium f_int = f_ext + reactions). Starts from an unloaded state.
    double external_work() const { return external_work_; }

  private:
    // Free-DoF residual norm at u (ghosted) and the force scale; fills internal_force.
    double free_residual_norm(const VectorType &internal_force, const VectorType &external_force,
                              double &force_scale) const;
    std::string worst_point_description();

    SolidMechanicsProblem &problem_;
    LinearSolver linear_solver_;
    NewtonReport last_report_;
    unsigned int total_iterations_ = 0;
    unsigned int total_cutbacks_ = 0;
    double external_work_ = 0;
    VectorType previous_internal_force_;
  };
} // namespace fem
