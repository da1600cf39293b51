// Explicit dynamics: central differences (velocity Verlet form) with the row-sum lumped mass,
// optional Rayleigh damping C = alpha M + beta K, and energy bookkeeping.
//
//   v_{n+1/2} = v_n + dt/2 a_n,  u_{n+1} = u_n + dt v_{n+1/2}  (prescribed DoFs follow u_D(t))
//   (1 + alpha dt/2) M a_{n+1} = f_ext - f_int(u_{n+1}) - alpha M v_{n+1/2} - beta (f_int(u_{n+1}) - f_int(u_n))/dt
//   v_{n+1} = v_{n+1/2} + dt/2 a_{n+1}
// Mass damping is treated semi-implicitly (no step limit); stiffness damping uses the rate of the
// internal force (beta K v for linear elasticity, also valid with plasticity) and shrinks the
// stable step to (2/omega)(sqrt(1+xi^2) - xi), xi = beta omega/2.
// Elastic scenes compute f_int = K u with the assembled stiffness; plastic ones by quadrature
// with the return mapping, committing the history every step.
// Energies (trapezoidal work sums): kinetic + internal + damping - external - reaction = initial.
#pragma once

#include "fem/SolidMechanicsProblem.h"

#include <vector>

namespace fem
{
  class ExplicitDynamics
  {
  public:
    using VectorType = SolidMechanicsProblem::VectorType;

    struct Energies
    {
      double kinetic = 0;
      double internal = 0;      // stored elastic + dissipated plastic work
      double external_work = 0; // by f_ext
      double reaction_work = 0; // by the prescribed-displacement DoFs
      double damping_work = 0;  // dissipated by Rayleigh damping
      double initial = 0;       // kinetic + internal at the start
      double peak = 0;          // largest energy scale reached so far
      // Zero for exact energy conservation.
      double balance() const { return kinetic + internal + damping_work - external_work - reaction_work - initial; }
      // The current energy scale: the largest of the terms above.
      double scale() const;
      // balance() relative to the largest energy scale reached so far (a run starting at rest
      // has no meaningful scale in its first steps).
      double relative_balance() const { return peak > 0 ? balance() / peak : 0.0; }
    };

    // time_step 0: settings' safety x critical time step. A larger step than critical is refused
    // (std::invalid_argument; the runner checks first and names the parameter).
    ExplicitDynamics(SolidMechanicsProblem &problem, double time_step);

    double time_step() const { return time_step_; }
    double critical_time_step() const { return critical_time_step_; }
    // Before initialize(): initial velocity (default 0). The initial displacement is the
    // problem's solution.
    void set_initial_velocity(const VectorType &velocity);
    void initialize();
    void advance();
    // Makes the quadrature-point stresses match the current displacement (elastic runs use K u
    // between outputs and do not touch them).
    void synchronize_stresses();

    // What a checkpoint holds besides the problem's own state (solution, residual, time, history):
    // the owned entries of velocity, acceleration and the internal and external forces of the
    // current step (the next step's work sums and stiffness damping need them), energies, steps.
    struct State
    {
      std::vector<double> velocity, acceleration, internal_force, external_force;
      Energies energies;
      unsigned long n_steps = 0;
    };
    State state() const;
    // Instead of initialize(): continue from a state (the problem's state restored first).
    void restore(const State &state);

    const VectorType &velocity() const { return velocity_; }
    const VectorType &acceleration() const { return acceleration_; }
    const Energies &energies() const { return energies_; }
    unsigned long n_steps() const { return n_steps_; }

  private:
    void internal_force(const VectorType &u_ghosted, VectorType &f);
    double kinetic_energy(const VectorType &v) const;

    SolidMechanicsProblem &problem_;
    double time_step_;
    double critical_time_step_;
    bool use_stiffness_matrix_;
    SolidMechanicsProblem::MatrixType stiffness_;
    VectorType velocity_, acceleration_, internal_force_, external_force_, residual_;
    VectorType v_half_, du_, u_new_, f_int_new_, f_ext_new_; // work vectors of one step
    VectorType ghosted_;
    std::vector<unsigned char> constrained_; // by local index of the owned DoFs
    std::vector<std::pair<std::size_t, SolidMechanicsProblem::DirichletDof>> owned_dirichlet_; // local index, DoF
    Energies energies_;
    unsigned long n_steps_ = 0;
    bool initialized_ = false;
  };
} // namespace fem
