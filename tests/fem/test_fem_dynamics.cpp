// FEM explicit dynamics: free vibration of a slender cantilever against beam theory, energy
// conservation, Rayleigh damping, and the element-wise stability bound.
#include "fem/ExplicitDynamics.h"
#include "fem/SolidMechanicsProblem.h"
#include "fem/StaticSolver.h"
#include "tests/fem/FemTestModels.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>

using dealii::Point;
using fem::ExplicitDynamics;
using fem::FemSettings;
using fem::SolidMechanicsProblem;
using namespace fem_test;

namespace
{
  constexpr double L = 0.2, b = 0.01, h = 0.01;

  FemSettings beam_settings()
  {
    FemSettings s;
    s.degree = 2;
    s.subdivisions = {{20, 1, 1}};
    return s;
  }

  // Static tip deflection (mostly the first mode) as the initial displacement.
  SolidMechanicsProblem::VectorType initial_deflection()
  {
    dsem::Model m = beam(L, b, h, false);
    force(m, "x+", {{0, 0, -10}});
    SolidMechanicsProblem p(m, beam_settings(), MPI_COMM_WORLD);
    p.setup();
    fem::StaticSolver(p).advance_to(1.0);
    return p.solution();
  }

  dsem::Model dynamic_beam()
  {
    dsem::Model m = beam(L, b, h, false);
    m.analysis.type = dsem::Analysis::Type::dynamic;
    return m;
  }
} // namespace

TEST(FemDynamics, CantileverFirstPeriodMatchesBeamTheoryAndConservesEnergy)
{
  SolidMechanicsProblem p(dynamic_beam(), beam_settings(), MPI_COMM_WORLD);
  p.setup();
  p.set_solution(initial_deflection());
  ExplicitDynamics dynamics(p, 0.0);
  dynamics.initialize();
  EXPECT_GT(dynamics.energies().initial, 0.0);

  // Euler-Bernoulli: omega_1 = 1.8751^2 sqrt(EI / (rho A L^4)); at L/h = 20 shear and rotary
  // inertia lengthen the period by about 0.15 %.
  const double E = 200e9, rho = 7850, I = b * h * h * h / 12, A = b * h;
  const double beta = 1.875104068711961;
  const double period = 2 * M_PI / (beta * beta * std::sqrt(E * I / (rho * A * std::pow(L, 4))));
  double previous = p.mean_displacement(p.probes()[0])[2], previous_time = 0, max_error = 0;
  std::vector<double> upward_crossings;
  while (p.time() < 3.2 * period)
    {
      dynamics.advance();
      const double w = p.mean_displacement(p.probes()[0])[2];
      if (previous < 0 && w >= 0)
        upward_crossings.push_back(previous_time + (p.time() - previous_time) * (-previous) / (w - previous));
      previous = w;
      previous_time = p.time();
      max_error = std::max(max_error, std::abs(dynamics.energies().balance()) / dynamics.energies().initial);
    }
  ASSERT_EQ(upward_crossings.size(), 3u);
  const double measured = (upward_crossings.back() - upward_crossings.front()) / 2;
  std::cout << "[ measured ] cantilever T_FEM / T_beam = " << measured / period << ", max energy error "
            << max_error << " over " << dynamics.n_steps() << " steps of " << dynamics.time_step() << " s" << std::endl;
  EXPECT_NEAR(measured / period, 1.0, 0.02);
  EXPECT_LT(max_error, 1e-3);
  // Undamped, unloaded and fixed supports: no work in or out.
  EXPECT_EQ(dynamics.energies().external_work, 0.0);
  EXPECT_NEAR(dynamics.energies().reaction_work, 0.0, 1e-12 * dynamics.energies().initial);
}

TEST(FemDynamics, RayleighDampingDissipatesAndBalances)
{
  FemSettings s = beam_settings();
  s.rayleigh_alpha = 200;    // [1/s]
  s.rayleigh_beta = 2e-7;    // [s]
  SolidMechanicsProblem p(dynamic_beam(), s, MPI_COMM_WORLD);
  p.setup();
  p.set_solution(initial_deflection());
  ExplicitDynamics dynamics(p, 0.0);
  dynamics.initialize();
  const double initial = dynamics.energies().initial;
  for (int k = 0; k < 8000; ++k)
    dynamics.advance();
  const auto &e = dynamics.energies();
  EXPECT_LT(e.kinetic + e.internal, 0.9 * initial) << "damping must remove energy";
  EXPECT_GT(e.damping_work, 0.1 * initial);
  EXPECT_LT(std::abs(e.balance()) / initial, 1e-3);
  // Stiffness damping shrinks the stable step: (2/omega)(sqrt(1 + xi^2) - xi).
  SolidMechanicsProblem undamped(dynamic_beam(), beam_settings(), MPI_COMM_WORLD);
  undamped.setup();
  const double omega = undamped.maximal_frequency_bound(), xi = s.rayleigh_beta * omega / 2;
  EXPECT_NEAR(p.critical_time_step(), 2 / omega * (std::sqrt(1 + xi * xi) - xi), 1e-12 / omega);
  EXPECT_LT(p.critical_time_step(), undamped.critical_time_step());
}

TEST(FemDynamics, ElementFrequencyBoundIsAboveTheAssembledMaximum)
{
  // Power iteration on M^-1 K of a small distorted mesh: the true omega_max^2 must not exceed
  // the element bound, and the bound should not be grossly conservative.
  dsem::Model m = steel();
  m.geometry.size = {{0.03, 0.02, 0.01}};
  m.analysis.type = dsem::Analysis::Type::dynamic;
  for (const unsigned int degree : {1u, 2u})
    {
      FemSettings s;
      s.degree = degree;
      s.subdivisions = {{3, 2, 2}};
      s.mesh_distortion = 0.25;
      SolidMechanicsProblem p(m, s, MPI_COMM_WORLD);
      p.setup();
      SolidMechanicsProblem::MatrixType k;
      p.assemble_elastic_stiffness(k);
      SolidMechanicsProblem::VectorType x(p.locally_owned_dofs(), MPI_COMM_WORLD), y(x);
      for (const auto dof : p.locally_owned_dofs())
        x(dof) = std::sin(1.0 + 7.3 * dof);
      x.compress(dealii::VectorOperation::insert);
      double lambda = 0;
      for (int it = 0; it < 3000; ++it)
        {
          k.vmult(y, x);
          for (const auto dof : p.locally_owned_dofs())
            y(dof) /= p.lumped_mass()(dof);
          y.compress(dealii::VectorOperation::insert);
          // Rayleigh quotient of the symmetric form M^1/2 x.
          SolidMechanicsProblem::VectorType mx = x;
          mx.scale(p.lumped_mass());
          lambda = (y * mx) / (x * mx);
          x = y;
          x /= x.l2_norm();
        }
      const double omega_true = std::sqrt(lambda), omega_bound = p.maximal_frequency_bound();
      std::cout << "[ measured ] Q" << degree << ": omega_max / element bound = " << omega_true / omega_bound << std::endl;
      EXPECT_LE(omega_true, omega_bound * (1 + 1e-9));
      EXPECT_GT(omega_true, 0.5 * omega_bound);
    }
}

TEST(FemDynamics, PrescribedVelocityMovesTheSupportAndDoesWork)
{
  // A bar pulled at constant velocity: the end follows u = v t, the supports do the work that
  // appears as kinetic plus strain energy.
  dsem::Model m = steel();
  m.geometry.size = {{0.05, 0.01, 0.01}};
  m.analysis.type = dsem::Analysis::Type::dynamic;
  fix(m, "x-", {{true, true, true}});
  dsem::Constraint pull;
  pull.region = dsem::Region::parse("x+");
  pull.type = dsem::Constraint::Type::velocity;
  pull.components = {{true, false, false}};
  for (auto &v : pull.value)
    v = dsem::TimeFunction::constant(0.0);
  pull.value[0] = dsem::TimeFunction::constant(0.5);
  m.constraints.push_back(pull);
  m.output.probes.push_back({"end", dsem::Region::parse("x+")});
  FemSettings s;
  s.subdivisions = {{10, 1, 1}};
  SolidMechanicsProblem p(m, s, MPI_COMM_WORLD);
  p.setup();
  ExplicitDynamics dynamics(p, 0.0);
  dynamics.initialize();
  for (int k = 0; k < 2000; ++k)
    dynamics.advance();
  EXPECT_NEAR(p.mean_displacement(p.probes()[0])[0], 0.5 * p.time(), 1e-12);
  const auto &e = dynamics.energies();
  EXPECT_GT(e.reaction_work, 0.0);
  EXPECT_LT(std::abs(e.balance()) / e.reaction_work, 1e-2);
}
