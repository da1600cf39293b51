// FEM linear buckling (fem/LinearBuckling) against plate theory: the simply supported square
// plate in uniaxial compression, sigma_cr = k pi^2 D / (b^2 t) with k = (m b/a + a/(m b))^2
// (k = 4 for m = 1 on the square), D = E t^3 / (12 (1 - nu^2)).
//
// Model (full plate a x a x t, x, y in [0, a], z in [0, t], Q2 with B-bar, one cell through t):
//   loaded edges x- and x+: uniform normal pressure p (compression);
//   edge faces x-, x+, y-, y+: 3D "hard" simple support -- w and the tangential displacement
//   prescribed on every node of the face to their values in the exact uniform prestress (so the
//   mode has w = 0 and no tangential motion there, rotation free, while the Poisson thickening
//   and the in-plane strains are not restrained); the normal in-plane displacement is free;
//   in-plane rigid motions removed on the mid-plane centre lines: u_x = 0 on x = a/2 and u_y = 0
//   on y = a/2 (zero in the exact prestress and in every bending mode's mid-plane).
// So the prestress is exactly uniform, sigma_xx = -p and all other components zero (checked).
// The dsemfem scene data/scenes/fem_plate_buckling.prm cannot prescribe position-dependent
// displacements and uses mid-plane line supports instead (docs/validation.md, Buckling).
#include "dsem/base/InputError.h"
#include "dsem/base/RunFailure.h"
#include "dsem/model/Crack.h"
#include "dsem/solvers/StaticNewtonSolver.h"
#include "dsem/system/DsemSystem.h"
#include "fem/FemSettings.h"
#include "fem/FiniteStrainOnset.h"
#include "fem/LinearBuckling.h"
#include "fem/SolidMechanicsProblem.h"
#include "tests/fem/FemTestModels.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <vector>
#include <sstream>
#include <string>

using fem::FemSettings;
using fem::LinearBuckling;
using fem::SolidMechanicsProblem;
using namespace fem_test;

namespace
{
  std::string line_box(double x0, double y0, double z0, double x1, double y1, double z1)
  {
    std::ostringstream s;
    s.precision(17);
    s << "box(" << x0 << ", " << y0 << ", " << z0 << ", " << x1 << ", " << y1 << ", " << z1 << ")";
    return s.str();
  }

  // Pressure p_x (positive: compression) on x- and x+, p_y on y- and y+, at t = 1; the in-plane
  // rigid motions are removed on the mid-plane centre lines.
  dsem::Model compressed_plate(double a, double t, double p_x, double p_y = 0)
  {
    dsem::Model m = steel();
    m.geometry.origin = {{0, 0, 0}};
    m.geometry.size = {{a, a, t}};
    const double z = t / 2;
    fix(m, line_box(a / 2, 0, z, a / 2, a, z), {{true, false, false}});
    fix(m, line_box(0, a / 2, z, a, a / 2, z), {{false, true, false}});
    press(m, "x-", p_x);
    press(m, "x+", p_x);
    if (p_y != 0)
      {
        press(m, "y-", p_y);
        press(m, "y+", p_y);
      }
    return m;
  }

  // The support of the four edge faces, on every node of the face: u_z and the tangential
  // displacement equal their values in the exact uniform prestress (strains e for sigma_xx =
  // -p_x, sigma_yy = -p_y) times the load factor. The buckling mode then has w = 0 and no
  // tangential motion on the faces (the 3D "hard" simple support of the Navier solution,
  // rotation free) while the prestress stays exactly uniform. Measured alternatives at
  // uniaxial compression: w = 0 alone on the faces fights the Poisson thickening (up to 28% of p
  // in other stress components near the edges, sigma_cr 2.6% low); w = 0 on a mid-plane line
  // only is a line support, singular in 3D (sigma_cr / Kirchhoff drifts down with refinement:
  // 0.993, 0.986, 0.984 on 8, 16, 24 cells per side); the face support without the tangential
  // condition (Mindlin "soft" support) converges from 0.996 (8) to 0.987 (16).
  void support_edges(SolidMechanicsProblem &problem, double a, double t, double p_x, double p_y = 0)
  {
    const dsem::Model &m = problem.model();
    const double E = m.material.young_modulus, nu = m.material.poisson_ratio;
    const std::array<double, 3> e{{(-p_x + nu * p_y) / E, (-p_y + nu * p_x) / E, nu * (p_x + p_y) / E}};
    for (const char *face : {"x-", "x+", "y-", "y+"})
      {
        SolidMechanicsProblem::DisplacementCondition c;
        c.region = dsem::Region::parse(face);
        const bool x_face = face[0] == 'x';
        c.components = {{!x_face, x_face, true}};
        c.displacement = [e, a, t](const dealii::Point<3> &x, double time, unsigned int component) {
          const double exact[3] = {e[0] * (x[0] - a / 2), e[1] * (x[1] - a / 2), e[2] * (x[2] - t / 2)};
          return time * exact[component];
        };
        problem.add_displacement_condition(c);
      }
  }

  double critical_stress(double E, double nu, double b, double t, double k)
  {
    return k * M_PI * M_PI * plate_rigidity(E, nu, t) / (b * b * t);
  }

  FemSettings plate_settings(unsigned int n_xy, unsigned int n_z)
  {
    FemSettings s;
    s.degree = 2;
    s.subdivisions = {{n_xy, n_xy, n_z}};
    return s;
  }
} // namespace

TEST(FemLinearBuckling, SimplySupportedSquarePlateInUniaxialCompression)
{
  // b/t = 50, Q2 (B-bar), 16 x 16 x 1 cells: 3D hard simple support, so the first-order shear
  // correction 1 / (1 + pi^2 (m^2 + 1) (t/b)^2 / (6 (1 - nu) kappa)) = 0.9977 (m = 1), 0.9944
  // (m = 2) is the expected ratio to Kirchhoff. Measured on 8 / 12 / 16 cells per side: mode 1
  // 1.0014 / 0.9978 / 0.9969 (without B-bar 1.0029 / 0.9992 / 0.9982; 2 cells through the
  // thickness change it by < 0.03%).
  const double a = 0.1, t = 0.002, p = 1e6;
  const double E = 200e9, nu = 0.3;
  const dsem::Model m = compressed_plate(a, t, p);
  SolidMechanicsProblem problem(m, plate_settings(16, 1), MPI_COMM_WORLD);
  support_edges(problem, a, t, p);
  problem.setup();
  FemSettings::Buckling settings;
  settings.n_modes = 3;
  LinearBuckling buckling(problem, settings);
  buckling.compute_prestress();
  // The prestress is exactly uniform uniaxial: sigma_xx = -p, all else zero.
  double stress_error = 0;
  for (const auto &cell : problem.dof_handler().active_cell_iterators())
    if (cell->is_locally_owned())
      for (const auto &q : problem.quadrature_point_data(cell))
        {
          dealii::SymmetricTensor<2, 3> exact;
          exact[0][0] = -p;
          stress_error = std::max(stress_error, (q->committed_stress - exact).norm() / p);
        }
  EXPECT_LT(dealii::Utilities::MPI::max(stress_error, MPI_COMM_WORLD), 1e-9);

  buckling.solve();
  ASSERT_EQ(buckling.modes().size(), 3u);
  EXPECT_EQ(buckling.n_nonpositive(), 0u);
  // Modes m = 1, 2, 3 half-waves along x, one across: k = 4, 6.25, 11.11.
  const double k[3] = {4.0, 6.25, 100.0 / 9.0};
  for (unsigned int i = 0; i < 3; ++i)
    {
      const double ratio = buckling.modes()[i].factor * p / critical_stress(E, nu, a, t, k[i]);
      std::printf("square plate, Q2 16x16x1, mode %u: sigma_cr FEM / Kirchhoff = %.5f (residual %.1e)\n", i + 1,
                  ratio, buckling.modes()[i].residual);
      EXPECT_NEAR(ratio, 1.0, 0.01) << "mode " << i + 1;
      EXPECT_LT(buckling.modes()[i].residual, 1e-8);
    }

  // Mode 1 is w = sin(pi x / a) sin(pi y / a) on the mid-plane (scaled to 1 at the centre).
  double shape_error = 0;
  const LinearBuckling::VectorType &phi = buckling.modes()[0].shape;
  for (const auto dof : problem.locally_owned_dofs())
    if (problem.dof_component(dof) == 2 && std::abs(problem.support_point(dof)[2] - t / 2) < 1e-12)
      {
        const auto &x = problem.support_point(dof);
        shape_error = std::max(shape_error, std::abs(phi(dof) - std::sin(M_PI * x[0] / a) * std::sin(M_PI * x[1] / a)));
      }
  shape_error = dealii::Utilities::MPI::max(shape_error, MPI_COMM_WORLD);
  std::printf("mode 1 shape: max |w - sin sin| on the mid-plane nodes = %.2e\n", shape_error);
  EXPECT_LT(shape_error, 1e-2);
}

TEST(FemLinearBuckling, PlateInTensionOrUnloadedHasNoBucklingModeAndConstraintsGiveNoneEither)
{
  // The same plate pulled: -K_sigma is negative semi-definite, so no theta > 0 exists; the
  // constrained DoFs (zero rows of K_sigma) must not produce one either.
  const double a = 0.1, t = 0.002, p = -1e6;
  const dsem::Model m = compressed_plate(a, t, p);
  SolidMechanicsProblem problem(m, plate_settings(6, 1), MPI_COMM_WORLD);
  support_edges(problem, a, t, p);
  problem.setup();
  FemSettings::Buckling settings;
  settings.n_modes = 4;
  LinearBuckling buckling(problem, settings);
  buckling.compute_prestress();
  buckling.solve();
  EXPECT_TRUE(buckling.modes().empty());
  EXPECT_GE(buckling.n_nonpositive(), 4u);

  // Unloaded: K_sigma = 0, no eigenproblem to solve and no mode.
  const dsem::Model unloaded = compressed_plate(a, t, 0.0);
  SolidMechanicsProblem idle(unloaded, plate_settings(6, 1), MPI_COMM_WORLD);
  support_edges(idle, a, t, 0.0);
  idle.setup();
  LinearBuckling nothing(idle, settings);
  nothing.compute_prestress();
  nothing.solve();
  EXPECT_TRUE(nothing.modes().empty());
  EXPECT_EQ(nothing.n_nonpositive(), 0u);
}

TEST(FemLinearBuckling, RefusesPlasticMaterialAndTooManyModes)
{
  dsem::Model m = compressed_plate(0.1, 0.002, 1e6);
  m.material.plasticity = dsem::PlasticityModel::j2;
  FemSettings s = plate_settings(2, 1);
  SolidMechanicsProblem plastic(m, s, MPI_COMM_WORLD);
  plastic.setup();
  FemSettings::Buckling settings;
  try
    {
      LinearBuckling buckling(plastic, settings);
      FAIL();
    }
  catch (const dsem::InputError &e)
    {
      EXPECT_EQ(e.parameter(), "Material/plasticity");
    }
  dsem::Model cube = steel();
  cube.geometry.size = {{0.1, 0.1, 0.1}};
  fix(cube, "x-", {{true, true, true}});
  s.degree = 1;
  s.subdivisions = {{1, 1, 1}};
  SolidMechanicsProblem tiny(cube, s, MPI_COMM_WORLD); // 24 DoFs
  tiny.setup();
  settings.n_modes = 11;
  try
    {
      LinearBuckling buckling(tiny, settings);
      FAIL();
    }
  catch (const dsem::InputError &e)
    {
      EXPECT_EQ(e.parameter(), "Buckling/number of modes");
    }
}

TEST(FemLinearBuckling, CompressionWithTransverseTensionFindsThePositiveFactorsAmongNegativeOnes)
{
  // sigma_xx = -p, sigma_yy = +p: lambda p ((m/a)^2 - (n/b)^2) t = D pi^2 ((m/a)^2 + (n/b)^2)^2,
  // lowest at m = 2, n = 1: k = 25/3; the reversed load has the same factors with m and n
  // swapped, so |theta| comes in +- pairs and the negative ones crowd out half of every request.
  const double a = 0.1, t = 0.002, p = 1e6;
  const dsem::Model m = compressed_plate(a, t, p, -p);
  SolidMechanicsProblem problem(m, plate_settings(12, 1), MPI_COMM_WORLD);
  support_edges(problem, a, t, p, -p);
  problem.setup();
  FemSettings::Buckling settings;
  settings.n_modes = 2;
  LinearBuckling buckling(problem, settings);
  buckling.compute_prestress();
  buckling.solve();
  ASSERT_EQ(buckling.modes().size(), 2u);
  EXPECT_GT(buckling.n_nonpositive(), 0u);
  const double ratio = buckling.modes()[0].factor * p / critical_stress(200e9, 0.3, a, t, 25.0 / 3.0);
  // m = 3, n = 1: k = 100/8 = 12.5; m = 3, n = 2: k = 169/5 = 33.8; m = 4, n = 1: 289/15 = 19.3.
  const double second = buckling.modes()[1].factor * p / critical_stress(200e9, 0.3, a, t, 12.5);
  std::printf("compression + transverse tension, Q2 12x12x1: sigma_cr FEM / Kirchhoff = %.5f (m = 2), %.5f (m = 3)\n",
              ratio, second);
  EXPECT_NEAR(ratio, 1.0, 0.01);
  EXPECT_NEAR(second, 1.0, 0.01);
}

// ---- the uncracked strip: FEM linear buckling against the DSEM quasi-static elastic onset ----

namespace
{
  // Steel strip 100 x 40 x 2 mm; loaded ends clamped to rigid platens: x- fixed, x+ moved by
  // -shortening(t) along x with u_y = u_z = 0; the unloaded edges y-, y+ and the faces are free.
  dsem::Model strip_model(std::function<double(double)> shortening)
  {
    dsem::Model m = steel();
    m.geometry.size = {{0.1, 0.04, 0.002}};
    fix(m, "x-", {{true, true, true}});
    fix(m, "x+", {{false, true, true}});
    displace(m, "x+", 0, [shortening](double t) { return -shortening(t); });
    return m;
  }

  // FEM: Q2 (B-bar), reference shortening 1e-4 m; P_cr = lambda_1 x reaction at x+.
  double fem_strip_buckling_load(unsigned int nx, unsigned int ny, unsigned int nz, double &factor_2,
                                 bool b_bar = true)
  {
    dsem::Model m = strip_model([](double t) { return 1e-4 * t; });
    m.output.reactions.push_back({"platen", dsem::Region::parse("x+")});
    FemSettings s;
    s.subdivisions = {{nx, ny, nz}};
    s.b_bar = b_bar;
    SolidMechanicsProblem problem(m, s, MPI_COMM_WORLD);
    problem.setup();
    FemSettings::Buckling settings;
    settings.n_modes = 2;
    LinearBuckling buckling(problem, settings);
    buckling.compute_prestress();
    const double reaction = -problem.reaction_force(problem.reaction_regions()[0])[0];
    buckling.solve();
    factor_2 = buckling.modes().at(1).factor / buckling.modes().at(0).factor;
    return buckling.modes().at(0).factor * reaction;
  }

  struct SouthwellResult
  {
    double load = 0;        // 1 / slope of (w - w0) / P against w - w0
    double intercept = 0;   // w0 / P_cr in theory
    double highest_load = 0; // largest P of the fit
    unsigned int n_points = 0;
    unsigned int n_steps = 0;
  };

  // DSEM, 3 layers (centres: L = 1 mm), Newton at increasing platen shortening with a small
  // constant transverse pressure q0 on z+ as the out-of-plane imperfection. w = transverse
  // deflection of the centre sphere; w0 its value under q0 alone. For the first mode
  // w = w0 / (1 - P/P_cr), i.e. (w - w0) / P = (w - w0) / P_cr + w0 / P_cr (Southwell): P_cr is
  // the inverse slope, fitted by least squares to the points with w >= 2 w0 (P >= P_cr / 2, where
  // the first mode dominates); the loading stops at w = 10 w0 (P ~ 0.9 P_cr).
  SouthwellResult dsem_southwell(dsem::BoundaryRule rule, double step)
  {
    dsem::Model m = strip_model([](double t) { return t; }); // t = shortening [m]
    dsem::PressureLoad q;
    q.face = dsem::Region::parse("z+");
    q.value = dsem::TimeFunction::constant(5e3); // w0 ~ 1e-6 m = t / 2000
    m.loads.pressures.push_back(q);
    dsem::DsemSettings settings;
    settings.layers = 3;
    settings.boundary_rule = rule;
    dsem::DsemSystem system(m, settings);
    dsem::StaticNewtonSolver solver(system);
    dsem::VectorField u(system.n_spheres());
    const std::size_t centre = system.select(dsem::Region::parse("point(0.05, 0.02, 0.001)"), "centre").at(0);
    const std::vector<std::size_t> platen = system.select(dsem::Region::parse("x+"), "platen");
    solver.solve(0.0, u);
    const double w0 = std::abs(u.z[centre]);
    std::vector<double> x, y, loads;
    SouthwellResult result;
    for (unsigned int k = 1; k <= 200; ++k)
      {
        const double t = k * step;
        solver.solve(t, u);
        ++result.n_steps;
        const double load = -solver.reaction(t, u, platen)[0];
        const double w = std::abs(u.z[centre]);
        if (w >= 2 * w0)
          {
            x.push_back(w - w0);
            y.push_back((w - w0) / load);
            loads.push_back(load);
          }
        if (w >= 10 * w0)
          break;
      }
    const double n = x.size();
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      {
        sx += x[i];
        sy += y[i];
        sxx += x[i] * x[i];
        sxy += x[i] * y[i];
      }
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    result.load = 1 / slope;
    result.intercept = (sy - slope * sx) / n;
    result.highest_load = loads.empty() ? 0 : loads.back();
    result.n_points = x.size();
    return result;
  }
} // namespace

// ---- DSEM stability onset from the tangent: the equivalent of the FEM eigenproblem ----

namespace
{
  // Whether the constrained (free-free) lattice tangent at u is positive definite.
  // The block of the free (unconstrained) DoFs of a lattice matrix.
  Eigen::SparseMatrix<double> free_block(const dsem::DsemSystem &system, const Eigen::SparseMatrix<double> &K)
  {
    std::vector<long> index(system.n_dofs(), -1);
    long n = 0;
    for (std::size_t dof = 0; dof < system.n_dofs(); ++dof)
      if (!system.is_constrained(dof))
        index[dof] = n++;
    std::vector<Eigen::Triplet<double>> entries;
    for (int col = 0; col < K.outerSize(); ++col)
      for (Eigen::SparseMatrix<double>::InnerIterator e(K, col); e; ++e)
        if (index[e.row()] >= 0 && index[e.col()] >= 0)
          entries.emplace_back(index[e.row()], index[e.col()], e.value());
    Eigen::SparseMatrix<double> free(n, n);
    free.setFromTriplets(entries.begin(), entries.end());
    return free;
  }

  bool positive_definite(const Eigen::SparseMatrix<double> &A)
  {
    Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> cholesky(A);
    return cholesky.info() == Eigen::Success;
  }

  bool tangent_positive_definite(const dsem::DsemSystem &system, const dsem::VectorField &u,
                                 const dsem::LatticeState &state)
  {
    return positive_definite(free_block(system, system.tangent(u, state, state)));
  }

  // The DSEM's linear buckling load, the analogue of the FEM's: the lattice tangent linearised
  // about the unloaded state, K(t) = K0 + t (K(t1) - K0) / t1 from the equilibrium at a small
  // load parameter t1 (prestress and initial-displacement terms, both linear in t there), and
  // the smallest t at which it loses positive definiteness, by bisection in [0, t_max]. No
  // geometric nonlinearity of the prebuckling state, as in the FEM's linear buckling.
  struct LinearOnset
  {
    double load = 0;    // |reaction| scaled to the critical t
    double time = 0;    // critical load parameter
    double bracket = 0; // relative width of the final bracket
  };

  LinearOnset dsem_linear_buckling(const dsem::Model &m, dsem::BoundaryRule rule, double t1, double t_max,
                                   const std::string &reaction_region, unsigned int n_bisections = 12)
  {
    dsem::DsemSettings settings;
    settings.layers = 3;
    settings.boundary_rule = rule;
    dsem::DsemSystem system(m, settings);
    dsem::StaticNewtonSolver solver(system);
    const std::vector<std::size_t> spheres = system.select(dsem::Region::parse(reaction_region), "reaction");
    dsem::VectorField u(system.n_spheres());
    const dsem::LatticeState state = solver.state();
    const Eigen::SparseMatrix<double> K0 = free_block(system, system.tangent(u, state, state));
    solver.solve(t1, u);
    const Eigen::SparseMatrix<double> dK =
      (free_block(system, system.tangent(u, solver.state(), solver.state())) - K0) / t1;
    const double reaction = std::abs(solver.reaction(t1, u, spheres)[0]);
    LinearOnset onset;
    double good = 0, bad = t_max;
    if (positive_definite(Eigen::SparseMatrix<double>(K0 + t_max * dK)))
      return onset;
    for (unsigned int i = 0; i < n_bisections; ++i)
      {
        const double t = 0.5 * (good + bad);
        (positive_definite(Eigen::SparseMatrix<double>(K0 + t * dK)) ? good : bad) = t;
      }
    onset.time = good;
    onset.bracket = (bad - good) / good;
    onset.load = reaction * good / t1;
    return onset;
  }

  struct TangentOnset
  {
    double load = 0;       // |reaction| at the last stable state
    double time = 0;       // its load parameter
    double bracket = 0;    // relative width of the final bracket in t
    unsigned int n_solves = 0;
  };

  // Perfect structure (no imperfection): Newton on the geometrically nonlinear lattice at
  // increasing t, from `first` t_guess in steps of `step` t_guess, until the tangent at
  // equilibrium is no longer positive definite (the quasi-static elastic stability limit); then
  // n_bisections (from t = 0 when already the first state is unstable).
  TangentOnset dsem_tangent_onset(const dsem::Model &m, dsem::BoundaryRule rule, double t_guess,
                                  const std::string &reaction_region, double first = 0.5, double step = 0.1,
                                  unsigned int n_bisections = 10)
  {
    dsem::DsemSettings settings;
    settings.layers = 3;
    settings.boundary_rule = rule;
    dsem::DsemSystem system(m, settings);
    dsem::StaticNewtonSolver solver(system);
    const std::vector<std::size_t> spheres = system.select(dsem::Region::parse(reaction_region), "reaction");
    dsem::VectorField u(system.n_spheres()), good = u;
    TangentOnset onset;
    auto stable_at = [&](double t) {
      u = good;
      ++onset.n_solves;
      try
        {
          solver.solve(t, u);
        }
      catch (const dsem::RunFailure &)
        {
          return false; // a Newton tangent on the way was already indefinite
        }
      return tangent_positive_definite(system, u, solver.state());
    };
    double t_good = 0, t_bad = 0;
    for (unsigned int k = 0; k <= 60; ++k)
      {
        const double t = (first + step * k) * t_guess;
        if (!stable_at(t))
          {
            t_bad = t;
            break;
          }
        t_good = t;
        good = u;
      }
    if (t_bad == 0)
      return onset;
    for (unsigned int i = 0; i < n_bisections; ++i)
      {
        const double t = 0.5 * (t_good + t_bad);
        if (stable_at(t))
          {
            t_good = t;
            good = u;
          }
        else
          t_bad = t;
      }
    u = good;
    solver.solve(t_good, u);
    onset.time = t_good;
    onset.bracket = (t_bad - t_good) / t_good;
    onset.load = std::abs(solver.reaction(t_good, u, spheres)[0]);
    return onset;
  }
} // namespace

TEST(StripBuckling, DsemQuasiStaticOnsetAgainstFemLinearBuckling)
{
  // FEM reference, converged in the mesh (measured: 20x8x1 22160.6 N, 40x16x1 22082.1 N,
  // 40x16x2 22095.5 N, 60x24x1 22079.9 N).
  double ratio_fine = 0, ratio_2 = 0;
  const double fine = fem_strip_buckling_load(60, 24, 1, ratio_fine);
  const double fem = fem_strip_buckling_load(40, 16, 1, ratio_2);
  std::printf("strip FEM: P_cr = %.1f N on 40x16x1, %.1f N on 60x24x1 (lambda_2 / lambda_1 = %.3f)\n", fem, fine,
              ratio_2);
  EXPECT_LT(std::abs(fem / fine - 1), 1e-3);
  // Between the clamped-clamped wide column with the beam stiffness E I and with the plate
  // stiffness D b (free unloaded edges: anticlastic curvature lets part of nu act).
  const double beam = 4 * M_PI * M_PI * 200e9 * 0.04 * 8e-9 / 12 / 0.01;
  EXPECT_GT(fem, beam);
  EXPECT_LT(fem, beam / (1 - 0.09));

  // DSEM, the four boundary rules side by side.
  const std::array<dsem::BoundaryRule, 4> rules{
    {dsem::BoundaryRule::uniform, dsem::BoundaryRule::cell, dsem::BoundaryRule::seed, dsem::BoundaryRule::calibrated}};
  const char *names[4] = {"uniform", "cell", "seed", "calibrated"};
  std::array<double, 4> dsem{{0, 0, 0, 0}};
  for (unsigned int i = 0; i < 4; ++i)
    {
      const SouthwellResult r = dsem_southwell(rules[i], 1e-5);
      dsem[i] = r.load;
      std::printf("strip DSEM %-10s: Southwell P_cr = %.1f N = %.4f x FEM (%u points, highest P %.1f N, %u steps)\n",
                  names[i], r.load, r.load / fem, r.n_points, r.highest_load, r.n_steps);
      EXPECT_GE(r.n_points, 4u) << names[i];
      EXPECT_GT(r.intercept, 0.0) << names[i]; // w0 / P_cr
    }
  // Acceptance: the calibrated rule within 3%. The uniform rule is far too stiff in bending at 3
  // layers and over-predicts the load; cell and seed lie in between (the cell rule's D11 is
  // 1.275 D at 3 layers). Every revision lowers the critical load, as the seed found.
  EXPECT_NEAR(dsem[3] / fem, 1.0, 0.03);
  EXPECT_GT(dsem[0], dsem[2]);
  EXPECT_GT(dsem[2], dsem[1]);
  EXPECT_GT(dsem[1], dsem[3]);

  // The second onset criterion (used for the cracked plate): loss of positive definiteness of
  // the tangent of the perfect strip, calibrated rule; the FEM factor x 1e-4 m is the guess.
  const dsem::Model perfect = strip_model([](double t) { return t; });
  const TangentOnset onset =
    dsem_tangent_onset(perfect, dsem::BoundaryRule::calibrated, 1.365e-4, "x+", 0.9, 0.05, 7);
  std::printf("strip DSEM calibrated, tangent onset: P_cr = %.1f N = %.4f x FEM = %.4f x Southwell (bracket %.1e, "
              "%u solves)\n",
              onset.load, onset.load / fem, onset.load / dsem[3], onset.bracket, onset.n_solves);
  EXPECT_NEAR(onset.load / fem, 1.0, 0.03);
  EXPECT_NEAR(onset.load / dsem[3], 1.0, 0.01);
}

// ---- centre-cracked aluminium plate in tension: quarter model ----

namespace
{
  // 200 x 100 x 1 mm aluminium (E = 70 GPa, nu = 0.33), through crack of length c at the centre,
  // perpendicular to the load (x). Quarter model x in [0, 0.1], y in [0, 0.05]: the crack lies
  // on x = 0.1 for y in [0.05 - c/2, 0.05]; the ligament y in [0, 0.05 - c/2] of that plane is
  // the symmetry plane (u_x = 0, which also makes the slope dw/dx zero there), y = 0.05 the other
  // one (u_y = 0); the grip x- is clamped and pulled along -x by pull(t). Only modes symmetric
  // about both planes are represented.
  dsem::Model cracked_quarter(double c, std::function<double(double)> pull)
  {
    dsem::Model m = steel();
    m.material.young_modulus = 70e9;
    m.material.poisson_ratio = 0.33;
    m.material.density = 2700;
    m.geometry.size = {{0.1, 0.05, 0.001}};
    fix(m, "x-", {{false, true, true}});
    displace(m, "x-", 0, [pull](double t) { return -pull(t); });
    fix(m, line_box(0.1, 0, 0, 0.1, 0.05 - c / 2, 0.001), {{true, false, false}});
    fix(m, "y+", {{false, true, false}});
    return m;
  }

  // Critical far-field stress (full plate: reaction of the quarter / (W/2 t)).
  double fem_cracked_critical_stress(double c, unsigned int nx, unsigned int ny, double &factor_2, bool b_bar = true)
  {
    dsem::Model m = cracked_quarter(c, [](double t) { return 1e-4 * t; });
    m.output.reactions.push_back({"grip", dsem::Region::parse("x-")});
    FemSettings s;
    s.subdivisions = {{nx, ny, 1}};
    s.b_bar = b_bar;
    SolidMechanicsProblem problem(m, s, MPI_COMM_WORLD);
    problem.setup();
    FemSettings::Buckling settings;
    settings.n_modes = 2;
    LinearBuckling buckling(problem, settings);
    buckling.compute_prestress();
    const double reaction = problem.reaction_force(problem.reaction_regions()[0])[0]; // pulls: > 0 on x-? sign below
    buckling.solve();
    if (buckling.modes().size() < 2)
      return std::numeric_limits<double>::quiet_NaN();
    factor_2 = buckling.modes()[1].factor / buckling.modes()[0].factor;
    return buckling.modes()[0].factor * std::abs(reaction) / (0.05 * 0.001);
  }
} // namespace

TEST(CrackedPlateBuckling, FemFindsTheLocalFlankModeUnderTension)
{
  // Under tension the reversed load buckles the plate globally at a far lower |load| than the
  // compressed crack flanks buckle, so the negative 1/lambda crowd out the positive ones in the
  // largest-magnitude request and the largest-algebraic fallback has to find them. Reference:
  // the same model on 80 x 40 x 1 cells, 218.05 MPa (c = 40 mm; c = 20 mm: 40x20 961.7 MPa,
  // 80x40 949.2 MPa).
  double ratio_2 = 0;
  const double sigma = fem_cracked_critical_stress(0.04, 40, 20, ratio_2);
  std::printf("cracked plate c = 40 mm, FEM quarter 40x20x1: sigma_cr = %.3f MPa (lambda_2 / lambda_1 = %.3f)\n",
              sigma / 1e6, ratio_2);
  EXPECT_NEAR(sigma / 218.046e6, 1.0, 0.01);
  EXPECT_GT(ratio_2, 1.0);
}

namespace
{
  // The whole cracked plate, the crack cut into the box mesh (fem::SlitMesh), both grips clamped
  // and pulled apart by pull(t) each. Buckling factors and sigma_cr = factor x grip reaction / (W t).
  std::vector<double> fem_whole_cracked_critical_stresses(double c, unsigned int nx, unsigned int ny,
                                                          unsigned int n_modes, std::size_t &n_vertices)
  {
    dsem::Model m = steel();
    m.material.young_modulus = 70e9;
    m.material.poisson_ratio = 0.33;
    m.material.density = 2700;
    m.geometry.size = {{0.2, 0.1, 0.001}};
    std::ostringstream slit;
    slit.precision(17);
    slit << "slit(0.1, " << 0.05 - c / 2 << ", 0.1, " << 0.05 + c / 2 << ")";
    m.geometry.cracks.push_back(dsem::Crack::parse(slit.str()));
    for (const char *grip : {"x-", "x+"})
      {
        fix(m, grip, {{false, true, true}});
        const double sign = std::string(grip) == "x-" ? -1 : 1;
        displace(m, grip, 0, [sign](double t) { return sign * 1e-4 * t; });
      }
    m.output.reactions.push_back({"grip", dsem::Region::parse("x-")});
    FemSettings s;
    s.subdivisions = {{nx, ny, 1}};
    SolidMechanicsProblem problem(m, s, MPI_COMM_WORLD);
    problem.setup();
    n_vertices = problem.triangulation().n_vertices();
    FemSettings::Buckling settings;
    settings.n_modes = n_modes;
    LinearBuckling buckling(problem, settings);
    buckling.compute_prestress();
    const double reaction = problem.reaction_force(problem.reaction_regions()[0])[0];
    buckling.solve();
    std::vector<double> sigma;
    for (const auto &mode : buckling.modes())
      sigma.push_back(mode.factor * std::abs(reaction) / (0.1 * 0.001));
    return sigma;
  }
} // namespace

TEST(CrackedPlateBuckling, WholePlateOnASlitBoxMeshHasTheQuarterModeFirstAndModesTheQuarterCannotHold)
{
  // The whole plate on 40 x 20 x 1 cells is the mirror image of the quarter on 20 x 10 x 1: its
  // doubly symmetric mode must give the quarter's load to solver accuracy (the slit is cut right,
  // the crack faces are free, the tips shared). Below the quarter's second mode it has modes of
  // other symmetries, which the quarter cannot represent; the lowest is still the symmetric one
  // (measured on 80 x 40 x 1: 961.7, 1357.6, 1806.6 MPa for c = 20 mm; the quarter's second
  // mode is at 3.38 x the first).
  for (const double c : {0.02, 0.04})
    {
      double quarter_ratio_2 = 0;
      const double quarter = fem_cracked_critical_stress(c, 20, 10, quarter_ratio_2);
      std::size_t n_vertices = 0;
      const std::vector<double> whole = fem_whole_cracked_critical_stresses(c, 40, 20, 3, n_vertices);
      std::printf("cracked plate c = %.0f mm: quarter 20x10x1 %.3f MPa (lambda_2/lambda_1 %.3f); whole 40x20x1 "
                  "%.3f, %.3f, %.3f MPa\n",
                  c * 1e3, quarter / 1e6, quarter_ratio_2, whole[0] / 1e6, whole[1] / 1e6, whole[2] / 1e6);
      // The slit doubles the crack's interior vertex lines (c / 5 mm - 1 of them, 2 vertices each).
      EXPECT_EQ(n_vertices, 41u * 21u * 2u + (std::size_t(std::lround(c / 0.005)) - 1) * 2u) << c;
      ASSERT_EQ(whole.size(), 3u);
      EXPECT_NEAR(whole[0] / quarter, 1.0, 1e-6) << c;
      EXPECT_LT(whole[1] / whole[0], quarter_ratio_2) << c;
    }
}

namespace
{
  // The like-for-like reference of the DSEM linear buckling: the FEM quarter model's linear
  // sigma_cr on 80 x 40 x 1 cells [Pa].
  double fem_cracked_reference(double crack) { return crack == 0.02 ? 949.232e6 : 218.046e6; }

  // The like-for-like reference of the nonlinear DSEM onset: the FEM onset along the
  // geometrically nonlinear path (fem::FiniteStrainOnset) on 80 x 40 x 1 cells [Pa]
  // (FiniteStrainOnset.DISABLED_CrackedPlateFinerMeshes).
  double fem_cracked_finite_strain_reference(double crack) { return crack == 0.02 ? 1032.87e6 : 223.98e6; }

  // A DSEM onset of the quarter model (load, load parameter, bracket) over the FEM reference
  // `fem` [Pa], printed with its run time.
  double cracked_over_fem(double crack, const std::string &label, double fem,
                          const std::function<std::array<double, 3>(const dsem::Model &)> &onset)
  {
    const dsem::Model m = cracked_quarter(crack, [](double t) { return t; });
    const auto start = std::chrono::steady_clock::now();
    const std::array<double, 3> r = onset(m);
    const double sigma = r[0] / (0.05 * 0.001);
    std::printf("cracked c = %.0f mm DSEM %s: sigma_cr = %.3f MPa = %.4f x FEM (t = %.4g, bracket %.1e, %.0f s)\n",
                crack * 1e3, label.c_str(), sigma / 1e6, sigma / fem, r[1], r[2],
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    std::fflush(stdout);
    EXPECT_GT(r[0], 0.0) << label << ": no onset found";
    return sigma / fem;
  }

  // The nonlinear tangent onset, marching from 0.9 t_guess in steps of 0.05 t_guess, 7 bisections,
  // over the FEM nonlinear onset.
  double cracked_onset_over_fem(double crack, dsem::BoundaryRule rule, const char *name, double t_guess)
  {
    return cracked_over_fem(crack, std::string(name) + ", tangent onset", fem_cracked_finite_strain_reference(crack),
                            [&](const dsem::Model &m) {
      const TangentOnset r = dsem_tangent_onset(m, rule, t_guess, "x-", 0.9, 0.05, 7);
      return std::array<double, 3>{{r.load, r.time, r.bracket}};
    });
  }

  // The linear buckling of the lattice (t1: the small pull of the linearisation; t_max: the
  // bracket's end, about twice the FEM's critical pull).
  double linear_cracked_over_fem(double crack, dsem::BoundaryRule rule, const char *name)
  {
    const double t1 = crack == 0.02 ? 1e-5 : 4e-6, t_max = crack == 0.02 ? 8e-3 : 2e-3;
    return cracked_over_fem(crack, std::string(name) + ", linear buckling", fem_cracked_reference(crack),
                            [&](const dsem::Model &m) {
      const LinearOnset r = dsem_linear_buckling(m, rule, t1, t_max, "x-");
      return std::array<double, 3>{{r.load, r.time, r.bracket}};
    });
  }
} // namespace

// Long (about 5-16 min each on one core): run with --gtest_also_run_disabled_tests. Measured
// (docs/validation.md): c = 20 mm calibrated 1031.5 MPa = 0.9987 x the FEM nonlinear onset (938 s;
// 1.087 x the linear FEM); c = 40 mm calibrated 224.47 MPa = 1.0022 x (711 s), uniform 506.5 MPa
// (364 s). The calibrated rule is held to the acceptance's 5%; the uniform rule, too stiff in
// bending at 3 layers, to over-predicting by more than half (the strip: 2.26 x).
TEST(CrackedPlateBuckling, DISABLED_DsemTangentOnsetCalibratedShortCrack)
{
  EXPECT_NEAR(cracked_onset_over_fem(0.02, dsem::BoundaryRule::calibrated, "calibrated", 1.55e-3), 1.0, 0.05);
}

TEST(CrackedPlateBuckling, DISABLED_DsemTangentOnsetCalibratedLongCrack)
{
  EXPECT_NEAR(cracked_onset_over_fem(0.04, dsem::BoundaryRule::calibrated, "calibrated", 3.6e-4), 1.0, 0.05);
}

TEST(CrackedPlateBuckling, DISABLED_DsemTangentOnsetUniformShortCrack)
{
  EXPECT_GT(cracked_onset_over_fem(0.02, dsem::BoundaryRule::uniform, "uniform", 3.4e-3), 1.5);
}

TEST(CrackedPlateBuckling, DISABLED_DsemTangentOnsetUniformLongCrack)
{
  EXPECT_GT(cracked_onset_over_fem(0.04, dsem::BoundaryRule::uniform, "uniform", 7.2e-4), 1.5);
}

TEST(CrackedPlateBuckling, DsemLinearBucklingAgainstFem)
{
  // Like for like with the FEM's linear buckling: the lattice tangent linearised about the
  // unloaded plate (no geometric nonlinearity of the prebuckling state). The nonlinear onset
  // of the disabled tests reaches the load at 1.5% (c = 20 mm) and 0.36% (c = 40 mm) far-field
  // strain, where the crack has opened and the flanks have turned; this separates that from the
  // discretisation. Measured: 0.9987 and 1.0051 x FEM (nonlinear onset: 1.087 and 1.0295).
  EXPECT_NEAR(linear_cracked_over_fem(0.02, dsem::BoundaryRule::calibrated, "calibrated"), 1.0, 0.02);
  EXPECT_NEAR(linear_cracked_over_fem(0.04, dsem::BoundaryRule::calibrated, "calibrated"), 1.0, 0.02);
}

// The uniform rule side by side (about 2 min on one core): run with --gtest_also_run_disabled_tests.
TEST(CrackedPlateBuckling, DISABLED_DsemLinearBucklingUniformRule)
{
  EXPECT_GT(linear_cracked_over_fem(0.02, dsem::BoundaryRule::uniform, "uniform"), 1.5);
  EXPECT_GT(linear_cracked_over_fem(0.04, dsem::BoundaryRule::uniform, "uniform"), 1.5);
}

// ---- the geometrically nonlinear FEM reference (fem/FiniteStrainOnset) ----

namespace
{
  struct FiniteStrainCrackedPlate
  {
    double linear = 0;     // sigma_cr of LinearBuckling (B-bar) on the same mesh [Pa]
    double linear_full = 0; // the same without B-bar: the finite-strain model's element
    double linearised = 0; // sigma_cr of the finite-strain model linearised about the unloaded plate
    double onset = 0;      // sigma_cr along the nonlinear path
    double onset_pull = 0; // grip pull at the onset [m]
  };

  // The quarter model (cracked_quarter) on nx x ny x 1 Q2 cells. t_guess: about the critical
  // grip pull; the march starts at 0.9 t_guess in steps of 0.05 t_guess, 7 bisections.
  FiniteStrainCrackedPlate fem_finite_strain_cracked(double c, unsigned int nx, unsigned int ny, double t_guess)
  {
    FiniteStrainCrackedPlate r;
    double ratio_2 = 0;
    r.linear = fem_cracked_critical_stress(c, nx, ny, ratio_2);
    r.linear_full = fem_cracked_critical_stress(c, nx, ny, ratio_2, false);
    const dsem::Model m = cracked_quarter(c, [](double t) { return t; });
    FemSettings s;
    s.subdivisions = {{nx, ny, 1}};
    SolidMechanicsProblem problem(m, s, MPI_COMM_WORLD);
    problem.setup();
    const fem::RegionSelection grip(dsem::Region::parse("x-"), problem, "grip", false);
    fem::FiniteStrainOnset onset(problem);
    const double area = 0.05 * 0.001;
    const double t1 = 1e-3 * t_guess;
    const fem::FiniteStrainOnset::Onset linearised = onset.linearised_onset(t1, 3 * t_guess, 14);
    // At t1 the reaction is linear in the pull.
    r.linearised = linearised.time / t1 * std::abs(onset.reaction(grip)[0]) / area;
    const fem::FiniteStrainOnset::Onset nonlinear = onset.find_onset(t_guess, 0.9, 0.05, 7);
    r.onset = std::abs(onset.reaction(grip)[0]) / area;
    r.onset_pull = nonlinear.time;
    std::printf("cracked c = %.0f mm FEM %ux%ux1: linear buckling %.2f MPa (without B-bar %.2f), finite strain "
                "linearised %.2f MPa (%.5f x without B-bar), nonlinear onset %.2f MPa (%.4f x linearised) at pull "
                "%.4g mm (bracket %.1e, %u solves)\n",
                c * 1e3, nx, ny, r.linear / 1e6, r.linear_full / 1e6, r.linearised / 1e6, r.linearised / r.linear_full,
                r.onset / 1e6,
                r.onset / r.linearised, r.onset_pull * 1e3, nonlinear.bracket, nonlinear.n_solves);
    std::fflush(stdout);
    return r;
  }
} // namespace

TEST(FiniteStrainOnset, CrackedPlateLinearisedIsTheLinearBucklingAndTheNonlinearPathBucklesLater)
{
  // The linearisation keeps the initial-displacement terms (linear in the pull) that the linear
  // buckling analysis leaves out: measured 0.9906 x the latter on the same element.
  // The nonlinear path raises the onset by a mesh-independent 2.8% (1.0281, 1.0278 and 1.0280 on
  // 20x10x1, 40x20x1 and 80x40x1; the lattice: 1.024).
  const FiniteStrainCrackedPlate r = fem_finite_strain_cracked(0.04, 20, 10, 3.2e-4);
  EXPECT_NEAR(r.linearised / r.linear_full, 1.0, 0.02);
  EXPECT_NEAR(r.onset / r.linearised, 1.028, 0.003);
}

TEST(FiniteStrainOnset, StripWithAnInPlanePrebucklingPathBucklesAtTheLinearBucklingLoad)
{
  // The clamped strip's prebuckling state is a uniform in-plane shortening (strain 1.4e-3 at the
  // onset), so the finite-strain onset, its linearisation and the linear buckling analysis of the
  // same element (Q2 without B-bar) must agree to about that strain.
  double factor_2 = 0;
  const double linear = fem_strip_buckling_load(20, 8, 1, factor_2, false);
  const dsem::Model m = strip_model([](double t) { return t; });
  FemSettings s;
  s.subdivisions = {{20, 8, 1}};
  s.b_bar = false;
  SolidMechanicsProblem problem(m, s, MPI_COMM_WORLD);
  problem.setup();
  const fem::RegionSelection platen(dsem::Region::parse("x+"), problem, "platen", false);
  fem::FiniteStrainOnset onset(problem);
  const double t1 = 1e-7;
  const fem::FiniteStrainOnset::Onset linearised = onset.linearised_onset(t1, 3e-4, 14);
  const double linearised_load = linearised.time / t1 * std::abs(onset.reaction(platen)[0]);
  const fem::FiniteStrainOnset::Onset nonlinear = onset.find_onset(1.4e-4, 0.9, 0.05, 8);
  const double onset_load = std::abs(onset.reaction(platen)[0]);
  std::printf("strip FEM 20x8x1 without B-bar: linear buckling %.1f N, finite strain linearised %.1f N (%.5f x), "
              "nonlinear onset %.1f N (%.5f x) at %.4g mm (bracket %.1e)\n",
              linear, linearised_load, linearised_load / linear, onset_load, onset_load / linear,
              nonlinear.time * 1e3, nonlinear.bracket);
  EXPECT_NEAR(linearised_load / linear, 1.0, 2e-3); // measured 0.99992
  EXPECT_NEAR(onset_load / linear, 1.0, 2e-3);       // measured 0.99934
  EXPECT_LT(nonlinear.bracket, 5e-3);
  // A march that starts beyond the onset has no bracket: a diagnosis, not a wrong load.
  fem::FiniteStrainOnset late(problem);
  EXPECT_THROW(late.find_onset(1.6e-4, 1.0, 0.05, 1), dsem::RunFailure);
}

// Measurements for docs/validation.md (minutes): both cracks on the finer meshes.
TEST(FiniteStrainOnset, DISABLED_CrackedPlateFinerMeshes)
{
  for (const unsigned int n : {40u, 80u})
    {
      fem_finite_strain_cracked(0.04, n, n / 2, 3.6e-4);
      fem_finite_strain_cracked(0.02, n, n / 2, 1.45e-3);
    }
}
