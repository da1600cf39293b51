// Static DSEM solutions: apparent elastic constants of a block in uniaxial stress, a slender
// cantilever against Timoshenko beam theory, Newton against dynamic relaxation.
#include "DsemTestSupport.h"
#include "dsem/solvers/DynamicRelaxationSolver.h"
#include "dsem/solvers/StaticNewtonSolver.h"
#include "dsem/system/DsemSystem.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

using namespace dsem;

namespace
{
  std::array<double, 3> mean_displacement(const DsemSystem &system, const VectorField &u, const std::string &face)
  {
    std::array<double, 3> m{{0, 0, 0}};
    const auto spheres = system.select(Region::parse(face), "test");
    for (std::size_t s : spheres)
      for (int d = 0; d < 3; ++d)
        m[d] += u.component(d)[s] / spheres.size();
    return m;
  }

  Constraint fixed(const std::string &region, std::array<bool, 3> components)
  {
    Constraint c;
    c.region = Region::parse(region);
    c.type = Constraint::Type::fixed;
    c.components = components;
    return c;
  }

  // A cantilever along x clamped at x-, tip force P (total, along -z) on x+.
  Model cantilever(int layers, int n_length, double nu, double L, double P)
  {
    Model m = dsem_test::box_model({{n_length, layers, layers}}, L, 200e9, nu);
    m.constraints.push_back(fixed("x-", {{true, true, true}}));
    RegionForce tip;
    tip.region = Region::parse("x+");
    tip.value = {{TimeFunction::constant(0), TimeFunction::constant(0), TimeFunction::constant(-P)}};
    m.loads.forces.push_back(tip);
    m.analysis.n_load_steps = 1;
    return m;
  }
} // namespace

TEST(StaticSolve, UniaxialStressGivesInputElasticConstants)
{
  const double L = 1e-3;
  const std::array<int, 3> n{{8, 5, 4}};
  for (double nu : {0.0, 0.2, 0.3, 0.45})
    for (BoundaryRule rule : {BoundaryRule::cell})
      {
        Model m = dsem_test::box_model(n, L, 200e9, nu);
        const double Lx = m.geometry.size[0], Ly = m.geometry.size[1], Lz = m.geometry.size[2];
        // Rollers on x-, two lines against rigid motion, pull on x+ (strain 1e-6: linear regime).
        m.constraints.push_back(fixed("x-", {{true, false, false}}));
        m.constraints.push_back(fixed("box(0, 0, 0, 0, 0, 1)", {{false, true, false}}));
        m.constraints.push_back(fixed("box(0, 0, 0, 0, 1, 0)", {{false, false, true}}));
        Constraint pull;
        pull.region = Region::parse("x+");
        pull.type = Constraint::Type::displacement;
        pull.components = {{true, false, false}};
        pull.value[0] = TimeFunction::constant(1e-6 * Lx);
        m.constraints.push_back(pull);
        DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, rule, L));
        StaticNewtonSolver solver(system);
        VectorField u(system.n_spheres());
        solver.solve(1.0, u);
        const double F = solver.reaction(1.0, u, system.select(Region::parse("x+"), "test"))[0];
        const double strain = 1e-6;
        const double E = F / (Ly * Lz) / strain;
        const double lateral_y = (mean_displacement(system, u, "y+")[1] - mean_displacement(system, u, "y-")[1]) / Ly;
        const double lateral_z = (mean_displacement(system, u, "z+")[2] - mean_displacement(system, u, "z-")[2]) / Lz;
        std::printf("uniaxial stress, nu = %.2f: E = %.6g GPa (%.2e rel.), nu_y = %.6f, nu_z = %.6f\n", nu, E / 1e9,
                    E / 200e9 - 1, -lateral_y / strain, -lateral_z / strain);
        EXPECT_NEAR(E / 200e9, 1.0, 0.01) << nu;
        EXPECT_NEAR(-lateral_y / strain, nu, 0.01 * std::max(nu, 0.01)) << nu;
        EXPECT_NEAR(-lateral_z / strain, nu, 0.01 * std::max(nu, 0.01)) << nu;
      }
}

TEST(StaticSolve, SlenderCantileverMatchesTimoshenko)
{
  // Objective model, nu = 0.3, 9 layers through the thickness, length 20 thicknesses.
  const int layers = 9, n_length = 161;
  const double L = 1e-3, nu = 0.3, E = 200e9, P = 10.0;
  const Model m = cantilever(layers, n_length, nu, L, P);
  DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
  StaticNewtonSolver solver(system);
  VectorField u(system.n_spheres());
  const auto start = std::chrono::steady_clock::now();
  const auto report = solver.solve(1.0, u);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double tip = -mean_displacement(system, u, "x+")[2];
  const double length = (n_length - 1) * L, h = (layers - 1) * L, b = h;
  const double I = b * h * h * h / 12, A = b * h, G = E / (2 * (1 + nu));
  const double kappa = 10 * (1 + nu) / (12 + 11 * nu);
  const double timoshenko = P * length * length * length / (3 * E * I) + P * length / (kappa * G * A);
  std::printf("cantilever %d layers, l/h = %.0f: tip %.6e m, Timoshenko %.6e m, ratio %.4f "
              "(Newton %u iterations, %.2f s, %zu spheres)\n",
              layers, length / h, tip, timoshenko, tip / timoshenko, report.iterations, seconds, system.n_spheres());
  EXPECT_NEAR(tip / timoshenko, 1.0, 0.05);
}

TEST(StaticSolve, NewtonAndDynamicRelaxationAgree)
{
  const double L = 1e-3, P = 5.0;
  const Model m = cantilever(5, 41, 0.3, L, P);
  DsemSettings settings = dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L);
  settings.static_tolerance = 1e-9;
  DsemSystem system(m, settings);
  StaticNewtonSolver newton(system);
  VectorField u(system.n_spheres());
  auto t0 = std::chrono::steady_clock::now();
  newton.solve(1.0, u);
  const double t_newton = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t0 = std::chrono::steady_clock::now();
  DynamicRelaxationSolver relaxation(system, 0.9 * system.time_step_bound());
  const auto report = relaxation.solve(1.0);
  const double t_relaxation = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const VectorField &v = relaxation.integrator().displacement();
  double difference = 0, largest = 0;
  for (int d = 0; d < 3; ++d)
    for (std::size_t s = 0; s < system.n_spheres(); ++s)
      {
        difference = std::max(difference, std::abs(u.component(d)[s] - v.component(d)[s]));
        largest = std::max(largest, std::abs(u.component(d)[s]));
      }
  std::printf("Newton vs dynamic relaxation: max difference %.2e of max |u| (Newton %.3f s, relaxation %.3f s, "
              "%zu steps)\n",
              difference / largest, t_newton, t_relaxation, report.steps);
  EXPECT_LT(difference / largest, 1e-4);
}

TEST(StaticSolve, RelaxationOfALoadSwitchedOnAtRestIsNotTakenForAnInstability)
{
  // A ramped tip load (zero at t = 0) frozen at t = 1: the first relaxation step starts from rest
  // under the full load, so no load work has been counted yet when the step's energy is checked
  // (once read as an energy blow-up at step 1).
  const double L = 1e-3, P = 5.0;
  Model m = cantilever(3, 15, 0.3, L, P);
  TimeFunction ramp;
  ramp.expression = "-P*t";
  ramp.function = [P](double t) { return -P * t; };
  m.loads.forces.back().value[2] = ramp;
  DsemSettings settings = dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L);
  settings.static_tolerance = 1e-8;
  DsemSystem system(m, settings);
  VectorField u(system.n_spheres());
  StaticNewtonSolver(system).solve(1.0, u);
  DynamicRelaxationSolver relaxation(system, 0.9 * system.time_step_bound());
  DynamicRelaxationSolver::Report report;
  ASSERT_NO_THROW(report = relaxation.solve(1.0));
  const VectorField &v = relaxation.integrator().displacement();
  double difference = 0, largest = 0;
  for (int d = 0; d < 3; ++d)
    for (std::size_t s = 0; s < system.n_spheres(); ++s)
      {
        difference = std::max(difference, std::abs(u.component(d)[s] - v.component(d)[s]));
        largest = std::max(largest, std::abs(u.component(d)[s]));
      }
  std::printf("ramped load, relaxation from rest: %zu steps, max difference to Newton %.2e of max |u|\n", report.steps,
              difference / largest);
  EXPECT_LT(difference / largest, 1e-4);
}

TEST(StaticSolve, UnrestrainedBodyIsReportedAsSingular)
{
  Model m = dsem_test::box_model({{3, 3, 3}}, 1e-3, 200e9, 0.3);
  RegionForce f;
  f.region = Region::parse("x+");
  f.value = {{TimeFunction::constant(1.0), TimeFunction::constant(0), TimeFunction::constant(0)}};
  m.loads.forces.push_back(f);
  DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, 1e-3));
  StaticNewtonSolver solver(system);
  VectorField u(system.n_spheres());
  try
    {
      solver.solve(1.0, u);
      FAIL() << "a free-floating body must not solve";
    }
  catch (const std::exception &e)
    {
      EXPECT_NE(std::string(e.what()).find("not restrained"), std::string::npos) << e.what();
    }
}

TEST(ExternalLoads, PressureAndBodyForceIntegrateToTheirResultants)
{
  for (GeometryConvention convention : {GeometryConvention::centres, GeometryConvention::filled})
    {
      const double L = 1e-3, p = 2e6, b = -7.7e4;
      Model m;
      m.geometry.size = {{6e-3, 4e-3, 3e-3}};
      PressureLoad top;
      top.face = Region::parse("z+");
      top.value = TimeFunction::constant(p);
      m.loads.pressures.push_back(top);
      m.loads.body_force = {{0, 0, b}};
      DsemSettings settings = dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L);
      settings.convention = convention;
      DsemSystem system(m, settings);
      VectorField f(system.n_spheres());
      system.external_force(0.0, f);
      double total_z = 0, total_x = 0;
      for (std::size_t s = 0; s < system.n_spheres(); ++s)
        total_z += f.z[s], total_x += f.x[s];
      const double area = 6e-3 * 4e-3, volume = 6e-3 * 4e-3 * 3e-3;
      // Pressure pushes into the body (down on z+), the body force acts on the owned volumes.
      EXPECT_NEAR(total_z, -p * area + b * volume, 1e-9 * p * area);
      EXPECT_EQ(total_x, 0.0);
      double mass = 0;
      for (double v : system.mass())
        mass += v;
      EXPECT_NEAR(mass, m.material.density * volume, 1e-12 * m.material.density * volume);
    }
}
