#include "dsem/integrators/ExplicitIntegrator.h"

#include "dsem/base/RunFailure.h"

#include <cmath>
#include <sstream>

namespace dsem
{
  namespace
  {
    const char *class_name(SphereClass c)
    {
      switch (c)
        {
        case SphereClass::interior: return "interior";
        case SphereClass::surface: return "surface";
        case SphereClass::edge: return "edge";
        case SphereClass::corner: return "corner";
        default: return "other";
        }
    }
  } // namespace

  ExplicitIntegrator::ExplicitIntegrator(DsemSystem &system, double time_step, Damping damping)
    : system_(system), dt_(time_step), damping_(damping), committed_(system.initial_state()), trial_(committed_)
  {
    const std::size_t n = system.n_spheres();
    u_.resize(n), v_.resize(n), f_int_.resize(n), f_ext_.resize(n), reaction_.resize(n), f_int_old_.resize(n);
    v_previous_.resize(n);
    inv_mass_.resize(n);
    for (std::size_t s = 0; s < n; ++s)
      inv_mass_[s] = 1.0 / system.mass()[s];
    free_.assign(system.n_dofs(), 1);
    for (const auto &c : system.constraints())
      free_[c.dof] = 0;
  }

  void ExplicitIntegrator::initialize(double t0, const VectorField &u0, const VectorField &v0)
  {
    time_ = t0;
    n_steps_ = 0;
    const std::size_t n = system_.n_spheres();
    const std::vector<double> &m = system_.mass();
    u_ = u0.size() == n ? u0 : VectorField(n);
    const VectorField v_start = v0.size() == n ? v0 : VectorField(n);
    committed_ = trial_ = system_.initial_state();
    n_broken_ = 0;
    max_overlap_ = 0;
    system_.apply_displacement_constraints(load_time(), u_);
    compute_forces();
    f_int_old_ = f_int_;
    // v(-1/2) = v0 - dt/2 a0, so that the first kick gives v(1/2) = v0 + dt/2 a0.
    v_previous_ = v_start;
    double kinetic = 0;
    for (int d = 0; d < 3; ++d)
      for (std::size_t s = 0; s < n; ++s)
        {
          kinetic += 0.5 * m[s] * v_start.component(d)[s] * v_start.component(d)[s];
          if (free_[3 * s + d])
            v_previous_.component(d)[s] -= 0.5 * dt_ * (f_int_.component(d)[s] + f_ext_.component(d)[s]) * inv_mass_[s];
        }
    const double strain = energies_.strain;
    energies_ = EnergyBalance{};
    energies_.strain = strain;
    fracture_energy_ = 0;
    last_dissipation_ = 0;
    kick();
    energies_.dissipated = last_dissipation_ = 0;
    energies_.initial = energies_.kinetic_staggered + energies_.strain;
    energies_.energy_in = kinetic + std::abs(energies_.strain);
    energies_.peak_strain = energies_.strain;
  }

  void ExplicitIntegrator::freeze_loads_at(double load_time)
  {
    frozen_ = true;
    load_time_ = load_time;
    const VectorField before = u_, reaction_before = reaction_, external_before = f_ext_;
    system_.apply_displacement_constraints(load_time_, u_);
    for (const auto &c : system_.constraints())
      v_.component(c.dof % 3)[c.dof / 3] = v_previous_.component(c.dof % 3)[c.dof / 3] = 0.0;
    compute_forces();
    // Replace the last kick by one with the new loads, and account for the supports' move.
    energies_.dissipated -= last_dissipation_;
    kick();
    double work = 0;
    for (const auto &c : system_.constraints())
      {
        const int d = c.dof % 3;
        const std::size_t s = c.dof / 3;
        const double du = u_.component(d)[s] - before.component(d)[s];
        work += 0.5 * (reaction_before.component(d)[s] + external_before.component(d)[s] + reaction_.component(d)[s] +
                       f_ext_.component(d)[s]) * du;
      }
    energies_.external_work += work;
    energies_.energy_in += std::abs(work);
  }

  void ExplicitIntegrator::compute_forces()
  {
    const bool fracture = system_.settings().fracture();
    candidates_.clear();
    DsemSystem::ForceResult r = system_.internal_forces(u_, f_int_, committed_, trial_, fracture ? &candidates_ : nullptr);
    if (!candidates_.empty())
      {
        // Break now and re-evaluate at the same displacement: the elastic energy the bonds held
        // is released (dissipated by fracture).
        const double before = r.strain_energy;
        n_broken_ += system_.break_bonds(candidates_);
        candidates_.clear();
        r = system_.internal_forces(u_, f_int_, committed_, trial_, nullptr);
        const double released = before - r.strain_energy;
        fracture_energy_ += released;
        energies_.dissipated += released;
      }
    if (system_.has_plasticity())
      {
        std::swap(committed_, trial_);
        energies_.dissipated += r.plastic_work;
      }
    energies_.strain = r.strain_energy;
    contact_ = r.contact;
    max_overlap_ = std::max(max_overlap_, r.contact.max_overlap);
    system_.external_force(load_time(), f_ext_);
  }

  void ExplicitIntegrator::kick()
  {
    const std::size_t n = system_.n_spheres();
    const std::vector<double> &m = system_.mass();
    const DsemSettings &settings = system_.settings();
    const double dt = dt_;

    // Adaptive dynamic relaxation: damping from the current local stiffness estimate
    // (Kilic & Madenci 2010), c = 2 sqrt(u.K u / u.u) with K_ii = -(a_n - a_n-1) / (dt v_n-1/2).
    double c_adaptive = 0;
    if (damping_ == Damping::adaptive)
      {
        double numerator = 0, denominator = 0;
        for (int d = 0; d < 3; ++d)
          for (std::size_t s = 0; s < n; ++s)
            {
              const double u = u_.component(d)[s];
              const double v = v_previous_.component(d)[s];
              if (!free_[3 * s + d] || v == 0.0)
                continue;
              const double k = -(f_int_.component(d)[s] - f_int_old_.component(d)[s]) * inv_mass_[s] / (dt * v);
              numerator += u * u * k;
              denominator += u * u;
            }
        if (denominator > 0 && numerator > 0)
          c_adaptive = std::min(2.0 * std::sqrt(numerator / denominator), 1.9 / dt);
      }

    double dissipation = 0;
    const double alpha = settings.rayleigh_alpha, beta = settings.rayleigh_beta;
    const double cundall = settings.cundall_alpha;
    for (int d = 0; d < 3; ++d)
      {
        std::vector<double> &v = v_.component(d);
        const std::vector<double> &v_old = v_previous_.component(d);
        const std::vector<double> &fi = f_int_.component(d), &fe = f_ext_.component(d),
                                  &fi_old = f_int_old_.component(d);
        for (std::size_t s = 0; s < n; ++s)
          {
            if (!free_[3 * s + d])
              continue; // set below from the constraint
            const double v_minus = v_old[s];
            double F = fi[s] + fe[s];
            double v_plus = v_minus;
            switch (damping_)
              {
              case Damping::none:
                v_plus = v_minus + dt * F * inv_mass_[s];
                break;
              case Damping::rayleigh:
                {
                  // beta K v ~ -(f_int(n) - f_int(n-1)) / dt; alpha M v implicit at the mid-step.
                  const double f_beta = beta * (fi[s] - fi_old[s]) / dt;
                  F += f_beta;
                  v_plus = ((1 - 0.5 * alpha * dt) * v_minus + dt * F * inv_mass_[s]) / (1 + 0.5 * alpha * dt);
                  const double v_mid = 0.5 * (v_minus + v_plus);
                  dissipation += dt * (alpha * m[s] * v_mid * v_mid - f_beta * v_mid);
                  break;
                }
              case Damping::cundall:
                {
                  const double sign = v_minus > 0 ? 1.0 : (v_minus < 0 ? -1.0 : 0.0);
                  const double f_damp = -cundall * std::abs(F) * sign;
                  v_plus = v_minus + dt * (F + f_damp) * inv_mass_[s];
                  dissipation -= dt * f_damp * 0.5 * (v_minus + v_plus);
                  break;
                }
              case Damping::adaptive:
                {
                  v_plus = ((2 - c_adaptive * dt) * v_minus + 2 * dt * F * inv_mass_[s]) / (2 + c_adaptive * dt);
                  const double v_mid = 0.5 * (v_minus + v_plus);
                  dissipation += dt * c_adaptive * m[s] * v_mid * v_mid;
                  break;
                }
              }
            v[s] = v_plus;
          }
      }
    // Constrained components follow their prescription over the coming step; their reactions
    // (force of the support on the body) include the inertia of the prescribed motion.
    const double t_next = load_time() + (frozen_ ? 0.0 : dt);
    for (const auto &c : system_.constraints())
      {
        const int d = c.dof % 3;
        const std::size_t s = c.dof / 3;
        double &v = v_.component(d)[s];
        if (c.type == Constraint::Type::velocity)
          v = (*c.value)(load_time() + 0.5 * dt);
        else
          v = ((c.value ? (*c.value)(t_next) : 0.0) - u_.component(d)[s]) / dt;
        if (frozen_)
          v = 0.0;
        const double acceleration = (v - v_previous_.component(d)[s]) / dt;
        reaction_.component(d)[s] = m[s] * acceleration - f_int_.component(d)[s] - f_ext_.component(d)[s];
      }
    double kinetic = 0, kinetic_staggered = 0, kinetic_free = 0;
    for (int d = 0; d < 3; ++d)
      {
        const std::vector<double> &v = v_.component(d), &v_old = v_previous_.component(d);
        for (std::size_t s = 0; s < n; ++s)
          {
            const double mean = 0.5 * (v[s] + v_old[s]);
            const double k = 0.5 * m[s] * mean * mean;
            kinetic += k;
            kinetic_free += free_[3 * s + d] ? k : 0.0;
            kinetic_staggered += 0.5 * m[s] * v[s] * v_old[s];
          }
      }
    energies_.kinetic = kinetic;
    energies_.kinetic_staggered = kinetic_staggered;
    kinetic_free_ = kinetic_free;
    energies_.dissipated += dissipation;
    last_dissipation_ = dissipation;
  }

  void ExplicitIntegrator::step()
  {
    const std::size_t n = system_.n_spheres();
    const double dt = dt_;
    const VectorField f_ext_old = f_ext_, reaction_old = reaction_;
    // Drift with v(n+1/2), forces at n+1, kick to v(n+3/2).
    v_previous_ = v_;
    for (int d = 0; d < 3; ++d)
      {
        std::vector<double> &u = u_.component(d);
        const std::vector<double> &v = v_.component(d);
        for (std::size_t s = 0; s < n; ++s)
          u[s] += dt * v[s];
      }
    f_int_old_ = f_int_;
    time_ += dt;
    compute_forces();
    kick();
    // Work of loads and supports over the step (trapezoid).
    double work = 0;
    for (int d = 0; d < 3; ++d)
      {
        const std::vector<double> &v = v_previous_.component(d);
        const std::vector<double> &fe = f_ext_.component(d), &fe_old = f_ext_old.component(d);
        const std::vector<double> &r = reaction_.component(d), &r_old = reaction_old.component(d);
        for (std::size_t s = 0; s < n; ++s)
          {
            const double du = dt * v[s];
            if (du == 0.0)
              continue;
            double f = fe[s] + fe_old[s];
            if (!free_[3 * s + d])
              f += r[s] + r_old[s];
            work += 0.5 * f * du;
          }
      }
    energies_.external_work += work;
    energies_.energy_in += std::abs(work);
    energies_.peak_strain = std::max(energies_.peak_strain, energies_.strain);
    ++n_steps_;
    check_stability();
  }

  void ExplicitIntegrator::check_stability() const
  {
    // Positive energy of the free motion: kinetic energy of free components plus |strain energy|.
    const double positive_energy = kinetic_free_ + std::abs(energies_.strain);
    const double limit = system_.settings().energy_growth_limit;
    const bool finite = std::isfinite(positive_energy) && std::isfinite(energies_.kinetic);
    if (finite && !(positive_energy > limit * energies_.energy_in))
      return;
    // Locate the sphere with the largest (or a non-finite) velocity.
    std::size_t worst = 0;
    double worst_speed = -1;
    for (std::size_t s = 0; s < system_.n_spheres(); ++s)
      {
        const double speed = std::abs(v_.x[s]) + std::abs(v_.y[s]) + std::abs(v_.z[s]);
        if (!std::isfinite(speed))
          {
            worst = s;
            break;
          }
        if (speed > worst_speed)
          worst_speed = speed, worst = s;
      }
    const auto g = system_.lattice().grid_index(worst);
    const auto x = system_.lattice().reference_position(worst);
    const double bound = system_.time_step_bound();
    std::ostringstream out;
    out.precision(4);
    out << "unstable explicit integration at step " << n_steps_ << " (t = " << time_ << "): ";
    if (finite)
      out << "the energy of the lattice (" << positive_energy << " J) exceeds " << limit << " x the energy put in ("
          << energies_.energy_in << " J)";
    else
      out << "non-finite velocities or energy";
    out << "; worst sphere " << worst << " at grid (" << g[0] << ", " << g[1] << ", " << g[2] << "), x = (" << x[0]
        << ", " << x[1] << ", " << x[2] << "), class " << class_name(system_.lattice().sphere_class(worst))
        << "; time step " << dt_ << " s vs stability bound " << bound << " s; suggested time step "
        << std::min(0.5 * dt_, 0.9 * bound) << " s";
    throw RunFailure(out.str());
  }

  VectorField ExplicitIntegrator::velocity() const
  {
    VectorField v = v_;
    for (int d = 0; d < 3; ++d)
      for (std::size_t s = 0; s < system_.n_spheres(); ++s)
        v.component(d)[s] = 0.5 * (v_.component(d)[s] + v_previous_.component(d)[s]);
    return v;
  }

  std::array<double, 3> ExplicitIntegrator::reaction(const std::vector<std::size_t> &spheres) const
  {
    std::array<double, 3> r{{0, 0, 0}};
    for (std::size_t s : spheres)
      for (int d = 0; d < 3; ++d)
        if (!free_[3 * s + d])
          r[d] += reaction_.component(d)[s];
    return r;
  }

  double ExplicitIntegrator::residual_norm() const
  {
    double sum = 0;
    for (int d = 0; d < 3; ++d)
      for (std::size_t s = 0; s < system_.n_spheres(); ++s)
        if (free_[3 * s + d])
          {
            const double F = f_int_.component(d)[s] + f_ext_.component(d)[s];
            sum += F * F;
          }
    return std::sqrt(sum);
  }

  double ExplicitIntegrator::force_scale() const
  {
    double applied = 0, supports = 0;
    for (int d = 0; d < 3; ++d)
      for (std::size_t s = 0; s < system_.n_spheres(); ++s)
        {
          applied += f_ext_.component(d)[s] * f_ext_.component(d)[s];
          if (!free_[3 * s + d])
            {
              const double r = -(f_int_.component(d)[s] + f_ext_.component(d)[s]);
              supports += r * r;
            }
        }
    return std::max(std::sqrt(applied), std::sqrt(supports));
  }
} // namespace dsem
