#include "fem/StaticSolver.h"

#include "dsem/base/RunFailure.h"
#include "fem/MpiGather.h"

#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace fem
{
  using namespace dealii;

  StaticSolver::StaticSolver(SolidMechanicsProblem &problem)
    : problem_(problem)
    , linear_solver_(problem)
  {}

  StaticSolver::History StaticSolver::history() const
  {
    History h{external_work_, total_iterations_, total_cutbacks_, {}};
    for (const auto i : previous_internal_force_.locally_owned_elements())
      h.previous_internal_force.push_back(previous_internal_force_(i));
    return h;
  }

  void StaticSolver::restore(const History &h)
  {
    external_work_ = h.external_work;
    total_iterations_ = h.total_iterations;
    total_cutbacks_ = h.total_cutbacks;
    if (h.previous_internal_force.empty())
      return;
    previous_internal_force_.reinit(problem_.locally_owned_dofs(), problem_.mpi_communicator());
    std::size_t k = 0;
    for (const auto i : previous_internal_force_.locally_owned_elements())
      previous_internal_force_(i) = h.previous_internal_force[k++];
    previous_internal_force_.compress(dealii::VectorOperation::insert);
  }

  double StaticSolver::free_residual_norm(const VectorType &internal_force, const VectorType &external_force,
                                          double &force_scale) const
  {
    VectorType r = internal_force;
    r -= external_force;
    problem_.homogeneous_constraints().set_zero(r);
    force_scale = std::max(external_force.l2_norm(), internal_force.l2_norm());
    return r.l2_norm();
  }

  StaticSolver::NewtonReport StaticSolver::solve_increment(double t_new)
  {
    const FemSettings &settings = problem_.settings();
    const auto &owned = problem_.locally_owned_dofs();
    const auto &relevant = problem_.locally_relevant_dofs();
    const MPI_Comm comm = problem_.mpi_communicator();
    const auto &homogeneous = problem_.homogeneous_constraints();

    NewtonReport report;
    VectorType f_ext;
    problem_.external_force(t_new, f_ext);
    VectorType f_int(owned, comm), du(owned, comm), u(problem_.solution()), u_trial(owned, comm);
    VectorType u_ghosted(owned, relevant, comm);

    // Tangent predictor with the prescribed increments as inhomogeneous constraints.
    const AffineConstraints<double> predictor = problem_.increment_constraints(t_new);
    u_ghosted = u;
    problem_.assemble_system(u_ghosted, f_ext, predictor, f_int);
    try
      {
        du = 0;
        linear_solver_.solve(problem_.system_matrix(), du, problem_.system_rhs());
      }
    catch (const LinearSolver::Failure &e)
      {
        report.failure = e.what();
        last_report_ = report;
        return report;
      }
    predictor.distribute(du);
    u += du;
    report.n_iterations = 1;

    u_ghosted = u;
    problem_.assemble_system(u_ghosted, f_ext, homogeneous, f_int);
    double scale = 0;
    double norm = free_residual_norm(f_int, f_ext, scale);
    const double tiny = std::numeric_limits<double>::min();
    report.residual_norms.push_back(norm / std::max(scale, tiny));
    const double first_norm = norm;

    while (true)
      {
        if (norm <= settings.newton_tolerance * scale)
          {
            report.converged = true;
            break;
          }
        if (!std::isfinite(norm))
          {
            report.failure = "the residual is not finite";
            break;
          }
        if (norm > 1e8 * std::max(first_norm, scale))
          {
            report.failure = "Newton diverges (residual " + std::to_string(norm / std::max(scale, tiny)) + " x force scale)";
            break;
          }
        if (report.n_iterations >= settings.max_newton_iterations)
          {
            std::ostringstream s;
            s << "no convergence in " << report.n_iterations << " Newton iterations (relative residual "
              << norm / std::max(scale, tiny) << ", tolerance " << settings.newton_tolerance << ")";
            report.failure = s.str();
            break;
          }
        try
          {
            du = 0;
            linear_solver_.solve(problem_.system_matrix(), du, problem_.system_rhs());
          }
        catch (const LinearSolver::Failure &e)
          {
            report.failure = e.what();
            break;
          }
        homogeneous.distribute(du);
        ++report.n_iterations;

        // Full step first; its tangent is the next iteration's when it is accepted.
        u_trial = u;
        u_trial += du;
        u_ghosted = u_trial;
        problem_.assemble_system(u_ghosted, f_ext, homogeneous, f_int);
        const double full_norm = free_residual_norm(f_int, f_ext, scale);
        if (settings.line_search && !(full_norm <= (1 - 1e-4) * norm))
          {
            // Backtracking on ||r||: halve the step until the residual decreases; keep the best.
            double best_alpha = 1, best_norm = std::isfinite(full_norm) ? full_norm : std::numeric_limits<double>::max();
            double alpha = 1;
            for (unsigned int cut = 0; cut < 6; ++cut)
              {
                alpha *= 0.5;
                u_trial = u;
                u_trial.add(alpha, du);
                u_ghosted = u_trial;
                problem_.compute_internal_force(u_ghosted, f_int);
                double s = 0;
                const double trial_norm = free_residual_norm(f_int, f_ext, s);
                ++report.n_line_search_cuts;
                if (trial_norm < best_norm)
                  {
                    best_norm = trial_norm;
                    best_alpha = alpha;
                  }
                if (trial_norm <= (1 - 1e-4 * alpha) * norm)
                  break;
              }
            u.add(best_alpha, du);
            u_ghosted = u;
            problem_.assemble_system(u_ghosted, f_ext, homogeneous, f_int);
            norm = free_residual_norm(f_int, f_ext, scale);
          }
        else
          {
            u = u_trial;
            norm = full_norm;
          }
        report.residual_norms.push_back(norm / std::max(scale, tiny));
      }
    report.force_scale = scale;

    if (report.converged)
      {
        if (previous_internal_force_.size() == 0)
          previous_internal_force_.reinit(owned, comm);
        VectorType increment = u;
        increment -= problem_.solution();
        VectorType mean_force = previous_internal_force_;
        mean_force += f_int;
        external_work_ += 0.5 * (mean_force * increment);
        previous_internal_force_ = f_int;
        problem_.set_solution(u);
        problem_.commit_history();
        problem_.set_time(t_new);
        VectorType r = f_int;
        r -= f_ext;
        problem_.set_residual(r);
      }
    last_report_ = report;
    return report;
  }

  std::string StaticSolver::worst_point_description()
  {
    // The quadrature point with the largest plastic increment of the failed trial state.
    FEValues<3> fe_values(problem_.mapping(), problem_.fe(), problem_.quadrature(), update_quadrature_points);
    std::array<double, 4> worst{{-1, 0, 0, 0}};
    for (const auto &cell : problem_.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const auto data = problem_.quadrature_point_data(cell);
          bool reinit = false;
          for (unsigned int q = 0; q < data.size(); ++q)
            {
              const double increment =
                data[q]->trial.equivalent_plastic_strain - data[q]->committed.equivalent_plastic_strain;
              if (increment > worst[0])
                {
                  if (!reinit)
                    fe_values.reinit(cell);
                  reinit = true;
                  const Point<3> x = fe_values.quadrature_point(q);
                  worst = {{increment, x[0], x[1], x[2]}};
                }
            }
        }
    const auto all = all_gather_array(problem_.mpi_communicator(), worst);
    for (const auto &a : all)
      if (a[0] > worst[0])
        worst = a;
    if (worst[0] <= 0)
      return "no plastic flow in the last trial state";
    std::ostringstream s;
    s << "largest plastic strain increment " << worst[0] << " at (" << worst[1] << ", " << worst[2] << ", "
      << worst[3] << ")";
    return s.str();
  }

  StaticSolver::StepReport StaticSolver::advance_to(double t_target)
  {
    StepReport step;
    step.time = t_target;
    double t = problem_.time();
    const double full = t_target - t;
    const unsigned int max_level = problem_.settings().max_cutbacks;
    // The increment is full / 2^level: a failure halves it (at most max cut-backs levels, so the
    // smallest increment is bounded), an easy substep doubles it back.
    unsigned int level = 0;
    while (t_target - t > 1e-12 * std::max(std::abs(t_target), std::abs(full)))
      {
        const double dt = std::ldexp(full, -static_cast<int>(level));
        const double t_next = std::min(t + dt, t_target);
        const NewtonReport report = solve_increment(t_next);
        step.n_newton_iterations += report.n_iterations;
        total_iterations_ += report.n_iterations;
        if (report.converged)
          {
            t = t_next;
            ++step.n_substeps;
            // Grow back only after an easy substep, so that a step that needed a cut does not
            // thrash between a failing and a succeeding size.
            if (level > 0 && report.n_iterations <= std::max(2u, problem_.settings().max_newton_iterations / 2))
              --level;
            continue;
          }
        if (level >= max_level)
          {
            std::ostringstream s;
            s << "static load step to t = " << t_target << " failed at t = " << t_next << " (from t = " << t
              << ", increment " << dt << " = 2^-" << level << " of the load step, after " << max_level
              << " cut-backs): " << report.failure << "; " << worst_point_description()
              << ". Suggestions: more load steps (Analysis/load steps), more cut-backs (FEM/max cut-backs), "
                 "line search on; with perfect plasticity under prescribed forces the load may exceed the "
                 "collapse load -- prescribe a displacement instead.";
            throw dsem::RunFailure(s.str());
          }
        ++level;
        ++step.n_cutbacks;
        ++total_cutbacks_;
      }
    return step;
  }
} // namespace fem
