#include "fem/ExplicitDynamics.h"

#include "dsem/base/RunFailure.h"
#include "fem/MpiGather.h"

#include <deal.II/base/array_view.h>
#include <deal.II/base/mpi.h>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fem
{
  using namespace dealii;

  double ExplicitDynamics::Energies::scale() const
  {
    return std::max({std::abs(initial), std::abs(kinetic) + std::abs(internal), std::abs(external_work),
                     std::abs(reaction_work), std::abs(damping_work)});
  }

  ExplicitDynamics::ExplicitDynamics(SolidMechanicsProblem &problem, double time_step)
    : problem_(problem)
    , critical_time_step_(problem.critical_time_step())
    , use_stiffness_matrix_(!problem.is_plastic())
  {
    if (time_step == 0)
      time_step_ = problem.model().analysis.time_step_safety * critical_time_step_;
    else if (time_step > critical_time_step_ * (1 + 1e-12))
      throw std::invalid_argument("explicit time step " + std::to_string(time_step) + " s exceeds the stability limit " +
                                  std::to_string(critical_time_step_) + " s");
    else
      time_step_ = time_step;
    if (use_stiffness_matrix_)
      problem.assemble_elastic_stiffness(stiffness_);
    const auto &owned = problem.locally_owned_dofs();
    const MPI_Comm comm = problem.mpi_communicator();
    for (VectorType *v : {&velocity_, &acceleration_, &internal_force_, &external_force_, &residual_, &v_half_, &du_,
                          &u_new_, &f_int_new_, &f_ext_new_})
      v->reinit(owned, comm);
    ghosted_.reinit(owned, problem.locally_relevant_dofs(), comm);
    // The per-DoF loops below run over the owned entries in order (p::d numbering gives each
    // rank one contiguous range).
    AssertThrow(owned.n_intervals() <= 1, ExcMessage("owned DoFs must be one contiguous range"));
    constrained_.resize(owned.n_elements());
    for (std::size_t k = 0; k < constrained_.size(); ++k)
      constrained_[k] = problem.is_constrained(owned.nth_index_in_set(k));
    for (const auto &d : problem.dirichlet_dofs())
      if (owned.is_element(d.dof))
        owned_dirichlet_.emplace_back(owned.index_within_set(d.dof), d);
  }

  void ExplicitDynamics::set_initial_velocity(const VectorType &velocity)
  {
    AssertThrow(!initialized_, ExcMessage("set_initial_velocity() must come before initialize()"));
    velocity_ = velocity;
  }

  void ExplicitDynamics::internal_force(const VectorType &u_ghosted, VectorType &f)
  {
    if (use_stiffness_matrix_)
      stiffness_.vmult(f, problem_.solution());
    else
      {
        problem_.compute_internal_force(u_ghosted, f);
        problem_.commit_history();
      }
  }

  void ExplicitDynamics::synchronize_stresses()
  {
    ghosted_ = problem_.solution();
    VectorType f(problem_.locally_owned_dofs(), problem_.mpi_communicator());
    problem_.compute_internal_force(ghosted_, f);
    problem_.commit_history();
  }

  double ExplicitDynamics::kinetic_energy(const VectorType &v) const
  {
    VectorType mv = v;
    mv.scale(problem_.lumped_mass());
    return 0.5 * (mv * v);
  }

  void ExplicitDynamics::initialize()
  {
    const double t = problem_.time();
    VectorType u = problem_.solution();
    problem_.apply_prescribed_values(t, u);
    problem_.set_solution(u);
    synchronize_stresses();
    ghosted_ = problem_.solution();
    internal_force(ghosted_, internal_force_);
    problem_.external_force(t, external_force_);

    const double alpha = problem_.settings().rayleigh_alpha;
    {
      const double *m = problem_.lumped_mass().begin(), *f_ext = external_force_.begin(),
                   *f_int = internal_force_.begin(), *v = velocity_.begin();
      double *a = acceleration_.begin();
      for (std::size_t k = 0; k < constrained_.size(); ++k)
        a[k] = constrained_[k] ? 0.0 : (f_ext[k] - f_int[k] - alpha * m[k] * v[k]) / m[k];
    }

    residual_ = internal_force_;
    residual_ -= external_force_;
    problem_.set_residual(residual_);
    energies_ = Energies();
    energies_.kinetic = kinetic_energy(velocity_);
    energies_.internal = problem_.elastic_energy();
    energies_.initial = energies_.kinetic + energies_.internal;
    energies_.peak = energies_.scale();
    n_steps_ = 0;
    initialized_ = true;
  }

  ExplicitDynamics::State ExplicitDynamics::state() const
  {
    State s;
    for (const auto &[vector, values] : {std::pair{&velocity_, &s.velocity}, std::pair{&acceleration_, &s.acceleration},
                                         std::pair{&internal_force_, &s.internal_force},
                                         std::pair{&external_force_, &s.external_force}})
      values->assign(vector->begin(), vector->end());
    s.energies = energies_;
    s.n_steps = n_steps_;
    return s;
  }

  void ExplicitDynamics::restore(const State &s)
  {
    const std::size_t n = constrained_.size();
    for (const auto &[values, vector] : {std::pair{&s.velocity, &velocity_}, std::pair{&s.acceleration, &acceleration_},
                                         std::pair{&s.internal_force, &internal_force_},
                                         std::pair{&s.external_force, &external_force_}})
      {
        AssertThrow(values->size() == n, ExcMessage("explicit dynamics state of the wrong size"));
        std::copy(values->begin(), values->end(), vector->begin());
      }
    residual_ = problem_.residual();
    energies_ = s.energies;
    n_steps_ = s.n_steps;
    initialized_ = true;
  }

  void ExplicitDynamics::advance()
  {
    AssertThrow(initialized_, ExcMessage("call initialize() first"));
    const double dt = time_step_;
    const double t_new = problem_.time() + dt;
    const double alpha = problem_.settings().rayleigh_alpha;
    const double beta = problem_.settings().rayleigh_beta;
    const std::size_t n = constrained_.size();

    // Loops over the owned entries work on the raw local arrays: per-entry vector access and
    // temporary vectors cost more than the arithmetic at these sizes.
    {
      const double *v = velocity_.begin(), *a = acceleration_.begin(), *u = problem_.solution().begin();
      double *v_half = v_half_.begin(), *du = du_.begin(), *u_new = u_new_.begin();
      for (std::size_t k = 0; k < n; ++k)
        {
          v_half[k] = v[k] + 0.5 * dt * a[k];
          du[k] = dt * v_half[k];
          u_new[k] = u[k] + du[k];
        }
      for (const auto &[k, d] : owned_dirichlet_)
        {
          u_new[k] = problem_.prescribed_value(d, t_new);
          du[k] = u_new[k] - u[k];
          v_half[k] = du[k] / dt;
        }
    }
    problem_.set_solution(u_new_);
    problem_.set_time(t_new);
    internal_force(problem_.ghosted_solution(), f_int_new_);
    problem_.external_force(t_new, f_ext_new_);

    // New acceleration and velocity, reactions, damping and the work sums in one pass.
    double sums[5] = {0, 0, 0, 0, 0}; // internal, external, damping, reaction work, kinetic
    {
      const double *m = problem_.lumped_mass().begin(), *f_int = internal_force_.begin(),
                   *f_int_new = f_int_new_.begin(), *f_ext = external_force_.begin(), *f_ext_new = f_ext_new_.begin(),
                   *v_half = v_half_.begin(), *du = du_.begin();
      double *v = velocity_.begin(), *a = acceleration_.begin(), *r = residual_.begin();
      const double implicit = 1 + 0.5 * alpha * dt; // mass damping at v_{n+1}, solved for
      for (std::size_t k = 0; k < n; ++k)
        {
          const double damping = beta * (f_int_new[k] - f_int[k]) / dt + alpha * m[k] * v_half[k];
          double reaction = f_int_new[k] - f_ext_new[k];
          if (constrained_[k])
            {
              // Supports: f_int - f_ext + M a, with the prescribed motion's acceleration
              // (v_n = v_{n-1/2} there, since a = 0 at constrained DoFs).
              reaction += m[k] * (v_half[k] - v[k]) / dt + damping;
              sums[3] += 0.5 * (r[k] + reaction) * du[k];
              a[k] = 0;
            }
          else
            a[k] = (f_ext_new[k] - f_int_new[k] - damping) / (m[k] * implicit);
          r[k] = reaction;
          v[k] = v_half[k] + 0.5 * dt * a[k];
          sums[0] += 0.5 * (f_int[k] + f_int_new[k]) * du[k];
          sums[1] += 0.5 * (f_ext[k] + f_ext_new[k]) * du[k];
          sums[2] += damping * du[k];
          sums[4] += 0.5 * m[k] * v[k] * v[k];
        }
    }
    Utilities::MPI::sum(ArrayView<const double>(sums, 5), problem_.mpi_communicator(), ArrayView<double>(sums, 5));
    internal_force_.swap(f_int_new_);
    external_force_.swap(f_ext_new_);
    problem_.set_residual(residual_);

    energies_.internal += sums[0];
    energies_.external_work += sums[1];
    energies_.damping_work += sums[2];
    energies_.reaction_work += sums[3];
    energies_.kinetic = sums[4];
    energies_.peak = std::max(energies_.peak, energies_.scale());
    ++n_steps_;

    if (!std::isfinite(energies_.kinetic) || !std::isfinite(energies_.internal))
      {
        // Where: the node with a non-finite or the largest velocity.
        std::array<double, 4> worst{{-1, 0, 0, 0}};
        const double *v = velocity_.begin();
        const auto &owned = problem_.locally_owned_dofs();
        for (std::size_t k = 0; k < n; ++k)
          {
            const double speed = std::isfinite(v[k]) ? std::abs(v[k]) : std::numeric_limits<double>::max();
            if (speed > worst[0])
              {
                const Point<3> &x = problem_.support_point(owned.nth_index_in_set(k));
                worst = {{speed, x[0], x[1], x[2]}};
              }
          }
        for (const auto &a : all_gather_array(problem_.mpi_communicator(), worst))
          if (a[0] > worst[0])
            worst = a;
        std::ostringstream s;
        s << "explicit dynamics became unstable at step " << n_steps_ << ", t = " << t_new << " s, first at the node ("
          << worst[1] << ", " << worst[2] << ", " << worst[3] << ") (time step " << dt << " s, stability limit "
          << critical_time_step_ << " s); use Analysis/time step = 0 (automatic) or a step below "
          << problem_.model().analysis.time_step_safety * critical_time_step_ << " s";
        throw dsem::RunFailure(s.str());
      }
  }
} // namespace fem
