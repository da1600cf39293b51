// Explicit dynamics: P-wave speed, energy conservation of an undamped vibrating cantilever, the
// automatic time step, and detection of a run at 1.5x the critical time step.
#include "DsemTestSupport.h"
#include "dsem/base/RunFailure.h"
#include "dsem/integrators/ExplicitIntegrator.h"
#include "dsem/system/DsemSystem.h"

#include <gtest/gtest.h>

#include <cstdio>

using namespace dsem;

namespace
{
  Constraint fixed(const std::string &region, std::array<bool, 3> components)
  {
    Constraint c;
    c.region = Region::parse(region);
    c.components = components;
    return c;
  }

  // Clamped cantilever along x with an initial transverse velocity (x / l)^2 v0.
  struct Cantilever
  {
    Model model;
    Cantilever(int n_length, int layers, double nu, double L)
      : model(dsem_test::box_model({{n_length, layers, layers}}, L, 200e9, nu))
    {
      model.constraints.push_back(fixed("x-", {{true, true, true}}));
      model.analysis.type = Analysis::Type::dynamic;
    }
    VectorField initial_velocity(const DsemSystem &system, double v0) const
    {
      VectorField v(system.n_spheres());
      const double length = model.geometry.size[0];
      for (std::size_t s = 0; s < system.n_spheres(); ++s)
        {
          const double x = system.lattice().reference_position(s)[0] / length;
          v.z[s] = v0 * x * x;
        }
      return v;
    }
  };
} // namespace

TEST(ExplicitDynamics, PWaveTravelsAtTheDilatationalSpeed)
{
  for (double nu : {0.2, 0.3})
    {
      const double L = 1e-3, E = 200e9, rho = 7850;
      Model m = dsem_test::box_model({{241, 3, 3}}, L, E, nu, rho);
      // Uniaxial strain: rollers on the lateral faces; the x- face is driven with a velocity ramp.
      m.constraints.push_back(fixed("y-", {{false, true, false}}));
      m.constraints.push_back(fixed("y+", {{false, true, false}}));
      m.constraints.push_back(fixed("z-", {{false, false, true}}));
      m.constraints.push_back(fixed("z+", {{false, false, true}}));
      const double c_p = std::sqrt(m.material.p_wave_modulus() / rho);
      const double rise = 20 * L / c_p, v0 = 0.1;
      Constraint drive;
      drive.region = Region::parse("x-");
      drive.type = Constraint::Type::velocity;
      drive.components = {{true, false, false}};
      drive.value[0].function = [=](double t) { return v0 * std::min(t / rise, 1.0); };
      m.constraints.push_back(drive);
      m.analysis.type = Analysis::Type::dynamic;
      DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
      ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), Damping::none);
      integrator.initialize(0.0);

      // Arrival: the section's mean velocity reaches v0 / 2.
      const int stations[2] = {60, 180};
      double arrival[2] = {-1, -1};
      double previous[2] = {0, 0};
      while (arrival[1] < 0 && integrator.time() < 400 * L / c_p)
        {
          integrator.step();
          const VectorField v = integrator.velocity();
          for (int k = 0; k < 2; ++k)
            {
              double mean = 0;
              for (int j = 0; j < 3; ++j)
                for (int q = 0; q < 3; ++q)
                  mean += v.x[system.lattice().index(stations[k], j, q)] / 9.0;
              if (arrival[k] < 0 && mean >= 0.5 * v0)
                {
                  // Interpolate the crossing within the step.
                  const double f = (0.5 * v0 - previous[k]) / (mean - previous[k]);
                  arrival[k] = integrator.time() - (1 - f) * integrator.time_step();
                }
              previous[k] = mean;
            }
        }
      ASSERT_GT(arrival[1], 0) << "the front never arrived";
      const double speed = (stations[1] - stations[0]) * L / (arrival[1] - arrival[0]);
      std::printf("P wave, nu = %.1f: front speed %.5g m/s, c_P %.5g m/s, ratio %.4f\n", nu, speed, c_p, speed / c_p);
      EXPECT_NEAR(speed / c_p, 1.0, 0.02);
    }
}

TEST(ExplicitDynamics, UndampedCantileverConservesEnergy)
{
  for (double nu : {0.2, 0.3})
    {
      const double L = 1e-3;
      const Cantilever c(41, 5, nu, L);
      DsemSystem system(c.model, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
      ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), Damping::none);
      integrator.initialize(0.0, VectorField(), c.initial_velocity(system, 0.5));
      double worst = 0;
      for (int step = 0; step < 20000; ++step)
        {
          integrator.step();
          worst = std::max(worst, std::abs(integrator.energies().balance()));
        }
      const double peak = integrator.energies().peak_strain;
      std::printf("cantilever nu = %.1f, 20000 steps: max |energy drift| = %.2e of the peak strain energy %.3e J\n", nu,
                  worst / peak, peak);
      EXPECT_GT(peak, 0.1 * integrator.energies().initial); // it really vibrated
      EXPECT_LT(worst, 1e-3 * peak);
    }
}

TEST(ExplicitDynamics, ReleasedInitialDeflectionConservesEnergy)
{
  // Start from a deflected shape at rest: the energy balance counts the initial strain energy.
  const double L = 1e-3;
  const Cantilever c(31, 3, 0.3, L);
  DsemSystem system(c.model, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
  VectorField u(system.n_spheres());
  for (std::size_t s = 0; s < system.n_spheres(); ++s)
    {
      const double x = system.lattice().reference_position(s)[0] / c.model.geometry.size[0];
      u.z[s] = 1e-7 * x * x; // small: the balance is exact only for the linear part
    }
  ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), Damping::none);
  integrator.initialize(0.0, u);
  const double initial = integrator.energies().initial;
  EXPECT_GT(initial, 0.0);
  double worst = 0;
  for (int step = 0; step < 5000; ++step)
    {
      integrator.step();
      worst = std::max(worst, std::abs(integrator.energies().balance()));
    }
  EXPECT_LT(worst, 1e-6 * initial);
}

TEST(ExplicitDynamics, TimeStepBoundIsRigorousAndStable)
{
  struct Case
  {
    StiffnessModel model;
    BoundaryRule rule;
    GeometryConvention convention;
    double nu;
  };
  for (const Case &k : {Case{StiffnessModel::objective, BoundaryRule::cell, GeometryConvention::centres, 0.3},
                        Case{StiffnessModel::objective, BoundaryRule::uniform, GeometryConvention::filled, 0.0},
                        Case{StiffnessModel::objective, BoundaryRule::cell, GeometryConvention::centres, 0.49},
                        Case{StiffnessModel::classic, BoundaryRule::cell, GeometryConvention::centres, 0.2}})
    {
      const double L = 1e-3;
      Model m = dsem_test::box_model({{9, 6, 4}}, L, 200e9, k.nu);
      m.analysis.type = Analysis::Type::dynamic;
      DsemSettings settings = dsem_test::settings(k.model, k.rule, L);
      settings.convention = k.convention;
      DsemSystem system(m, settings);
      const double omega_bound = system.omega_max_bound();
      const double omega_power = system.omega_max_power_iteration(3000);
      EXPECT_GE(omega_bound, omega_power * (1 - 1e-9));
      std::printf("nu = %.2f: omega bound / power iteration = %.3f, bound step / (L/c_P) = %.3f\n", k.nu,
                  omega_bound / omega_power, system.time_step_bound() / system.interior_critical_step());
      // A free body kicked at random runs stably with the automatic step.
      VectorField v(system.n_spheres());
      for (std::size_t s = 0; s < system.n_spheres(); ++s)
        v.x[s] = 0.01 * std::sin(1.7 * s), v.y[s] = 0.01 * std::cos(2.3 * s), v.z[s] = 0.01 * std::sin(0.3 * s * s);
      ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), Damping::none);
      integrator.initialize(0.0, VectorField(), v);
      EXPECT_NO_THROW(for (int step = 0; step < 3000; ++step) integrator.step());
      EXPECT_LT(integrator.energies().relative_balance_error(), 1e-6);
    }
}

TEST(ExplicitDynamics, RunAboveTheCriticalStepIsStoppedWithADiagnosis)
{
  const double L = 1e-3;
  const Cantilever c(21, 3, 0.3, L);
  DsemSettings settings = dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L);
  settings.allow_unstable_time_step = true;
  DsemSystem system(c.model, settings);
  const double critical = 2.0 / system.omega_max_power_iteration(5000);
  ExplicitIntegrator integrator(system, 1.5 * critical, Damping::none);
  integrator.initialize(0.0, VectorField(), c.initial_velocity(system, 0.1));
  try
    {
      for (int step = 0; step < 100000; ++step)
        integrator.step();
      FAIL() << "a run at 1.5x the critical step was not detected";
    }
  catch (const RunFailure &e)
    {
      const std::string why = e.what();
      std::printf("detected after %zu steps: %s\n", integrator.n_steps(), why.c_str());
      for (const char *word : {"unstable", "step", "sphere", "grid", "suggested time step"})
        EXPECT_NE(why.find(word), std::string::npos) << word;
      EXPECT_LT(integrator.n_steps(), 1000u);
    }
}
