// Static hybrid coupling (coupling/): weights and their input checks, the static patch test
// (FEM outside, DSEM inside, a uniform strain imposed on the outer boundary: the exact linear
// field must come out everywhere and be an equilibrium of the coupled model, i.e. no ghost
// forces).
#include "coupling/HybridProblem.h"
#include "coupling/HybridStaticSolver.h"
#include "coupling/OverlapWeights.h"
#include "dsem/base/InputError.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace
{
  using coupling::CouplingSettings;
  using coupling::HybridProblem;
  using coupling::HybridStaticSolver;
  using coupling::OverlapWeights;

  dsem::Model steel_plate(double a, double t)
  {
    dsem::Model m;
    m.material.young_modulus = 200e9;
    m.material.poisson_ratio = 0.3;
    m.material.density = 7850;
    m.geometry.size = {{a, a, t}};
    m.analysis.n_load_steps = 1;
    m.analysis.end_time = 1;
    return m;
  }

  CouplingSettings centre_patch(double lo, double hi, double t, double width)
  {
    CouplingSettings c;
    c.dsem_lower = {{lo, lo, 0}};
    c.dsem_upper = {{hi, hi, t}};
    c.dsem_region_text = "test box";
    c.overlap_width = width;
    return c;
  }

  // The InputError's parameter, or "" when no error.
  std::string error_parameter(const dsem::Geometry &body, std::array<unsigned int, 3> n, double L,
                              const CouplingSettings &c)
  {
    try
      {
        OverlapWeights w(body, n, c);
        w.check_lattice_spacing(L);
      }
    catch (const dsem::InputError &e)
      {
        return e.parameter();
      }
    return "";
  }
} // namespace

TEST(CouplingWeights, PartitionOfUnityAndZones)
{
  dsem::Geometry body;
  body.size = {{0.06, 0.06, 0.006}};
  CouplingSettings c = centre_patch(0.0075, 0.0525, 0.006, 0.015); // 2 cells of 7.5 mm
  c.weight_floor = 0.05;
  const OverlapWeights w(body, {{8, 8, 2}}, c);
  EXPECT_EQ(w.zone({{0.005, 0.03, 0.003}}), OverlapWeights::Zone::fem);
  EXPECT_EQ(w.zone({{0.012, 0.03, 0.003}}), OverlapWeights::Zone::overlap);
  EXPECT_EQ(w.zone({{0.03, 0.03, 0.003}}), OverlapWeights::Zone::core);
  // Linear profile at the cell centres of a 2-cell band: xi = 1/4 and 3/4.
  EXPECT_DOUBLE_EQ(w.dsem_weight({{0.009, 0.03, 0.001}}), 0.25);
  EXPECT_DOUBLE_EQ(w.dsem_weight({{0.016, 0.03, 0.001}}), 0.75);
  for (double x = 0.0005; x < 0.06; x += 0.001)
    {
      const std::array<double, 3> p{{x, 0.0301, 0.002}};
      const double sum = w.dsem_weight(p) * (w.zone(p) != OverlapWeights::Zone::fem) + w.fem_weight(p);
      EXPECT_DOUBLE_EQ(sum, 1.0) << x;
    }
  c.profile = CouplingSettings::Profile::smooth;
  const OverlapWeights s(body, {{8, 8, 2}}, c);
  EXPECT_DOUBLE_EQ(s.dsem_weight({{0.009, 0.03, 0.001}}), 0.25 * 0.25 * (3 - 0.5));
  // The floor.
  c.weight_floor = 0.3;
  const OverlapWeights f(body, {{8, 8, 2}}, c);
  EXPECT_DOUBLE_EQ(f.dsem_weight({{0.009, 0.03, 0.001}}), 0.3);
  EXPECT_DOUBLE_EQ(f.fem_weight({{0.016, 0.03, 0.001}}), 0.3);
}

TEST(CouplingWeights, BadInputNamesTheParameter)
{
  dsem::Geometry body;
  body.size = {{0.06, 0.06, 0.006}};
  const std::array<unsigned int, 3> n{{8, 8, 2}};
  const double L = 0.0015;
  EXPECT_EQ(error_parameter(body, n, L, centre_patch(0.0075, 0.0525, 0.006, 0.0075)), "");
  // DSEM region outside the plate.
  EXPECT_EQ(error_parameter(body, n, L, centre_patch(0.045, 0.075, 0.006, 0.0075)), "Coupling/dsem region");
  CouplingSettings thick = centre_patch(0.0075, 0.0525, 0.006, 0.0075);
  thick.dsem_upper[2] = 0.008;
  EXPECT_EQ(error_parameter(body, n, L, thick), "Coupling/dsem region");
  // Not on cell faces.
  EXPECT_EQ(error_parameter(body, n, L, centre_patch(0.008, 0.0525, 0.006, 0.0075)), "Coupling/dsem region");
  // Overlap narrower than one element, not whole cells, or leaving no core.
  EXPECT_EQ(error_parameter(body, n, L, centre_patch(0.0075, 0.0525, 0.006, 0.005)), "Coupling/overlap width");
  EXPECT_EQ(error_parameter(body, n, L, centre_patch(0.0075, 0.0525, 0.006, 0.01)), "Coupling/overlap width");
  EXPECT_EQ(error_parameter(body, n, L, centre_patch(0.0075, 0.0525, 0.006, 0.015)), "");
  EXPECT_EQ(error_parameter(body, n, L, centre_patch(0.0075, 0.0525, 0.006, 0.0225)), "Coupling/overlap width");
  // Weights outside [0, 1] through the floor.
  for (double floor : {-0.1, 0.5, 1.5})
    {
      CouplingSettings c = centre_patch(0.0075, 0.0525, 0.006, 0.0075);
      c.weight_floor = floor;
      EXPECT_EQ(error_parameter(body, n, L, c), "Coupling/weight floor") << floor;
    }
  // FE cells that are no multiple of the lattice spacing.
  EXPECT_EQ(error_parameter(body, n, 0.002, centre_patch(0.0075, 0.0525, 0.006, 0.0075)), "FEM/subdivisions");
}

namespace
{
  struct PatchOutcome
  {
    double displacement_error = 0; // max |u - u_exact| / max |u_exact| over nodes and spheres
    double residual_exact = 0;     // ||g||_inf at the exact field / typical nodal force
    double residual_solved = 0;
    std::size_t n_tied = 0, n_spheres = 0;
  };

  // Plane-stress uniform strain (traction-free top and bottom faces), imposed on the four lateral
  // faces of the FE: u = E X with E_zz = -nu/(1-nu)(E_xx + E_yy).
  PatchOutcome patch_test(HybridStaticSolver::Lattice lattice, CouplingSettings::Profile profile, double amplitude,
                          unsigned int degree = 1)
  {
    const double a = 0.06, t = 0.006, nu = 0.3;
    dsem::Model model = steel_plate(a, t);
    const double exx = 1.0 * amplitude, eyy = -0.4 * amplitude, exy = 0.7 * amplitude;
    const double ezz = -nu / (1 - nu) * (exx + eyy);
    const double E[3][3] = {{exx, exy, 0}, {exy, eyy, 0}, {0, 0, ezz}};
    auto exact = [E](const std::array<double, 3> &x, int c) {
      return E[c][0] * x[0] + E[c][1] * x[1] + E[c][2] * x[2];
    };
    std::vector<fem::SolidMechanicsProblem::DisplacementCondition> conditions;
    for (const char *face : {"x-", "x+", "y-", "y+"})
      {
        fem::SolidMechanicsProblem::DisplacementCondition d;
        d.region = dsem::Region::parse(face);
        d.displacement = [exact](const dealii::Point<3> &x, double, unsigned int c) {
          return exact({{x[0], x[1], x[2]}}, int(c));
        };
        d.parameter = "patch test";
        conditions.push_back(d);
      }
    fem::FemSettings fs;
    fs.degree = degree;
    fs.subdivisions = {{8, 8, 2}};
    dsem::DsemSettings ds;
    ds.layers = 5;
    ds.boundary_rule = dsem::BoundaryRule::cell;
    CouplingSettings cs = centre_patch(0.0075, 0.0525, t, 0.015);
    cs.profile = profile;
    HybridProblem problem(model, fs, ds, cs, MPI_COMM_WORLD, conditions);
    HybridStaticSolver solver(problem, lattice);

    PatchOutcome out;
    out.n_tied = problem.tied_spheres().size();
    out.n_spheres = problem.dsem().n_spheres();
    // Residual at the exact field (FE nodes and every sphere).
    auto &fem = problem.fem();
    fem::SolidMechanicsProblem::VectorType u = fem.solution();
    for (const auto i : fem.locally_owned_dofs())
      {
        const auto &x = fem.support_point(i);
        u(i) = exact({{x[0], x[1], x[2]}}, int(fem.dof_component(i)));
      }
    u.compress(dealii::VectorOperation::insert);
    fem.set_solution(u);
    const auto &lat = problem.dsem().lattice();
    dsem::VectorField &ud = problem.dsem_displacement();
    for (std::size_t s = 0; s < lat.n_spheres(); ++s)
      for (int c = 0; c < 3; ++c)
        ud.component(c)[s] = exact(lat.reference_position(s), c);
    const auto r = solver.residual(1.0);
    // A typical nodal force: the largest support reaction.
    double typical = 0;
    if (problem.is_root())
      for (const auto &d : fem.dirichlet_dofs())
        typical = std::max(typical, std::abs(r.fem_full[d.dof]));
    typical = dealii::Utilities::MPI::max(typical, MPI_COMM_WORLD);
    out.residual_exact = r.max_entry / typical;

    // Solve from zero.
    fem.set_solution(fem::SolidMechanicsProblem::VectorType(fem.locally_owned_dofs(), MPI_COMM_WORLD));
    ud.fill(0.0);
    const auto report = solver.solve(1.0);
    out.residual_solved = report.residual;
    double err = 0, scale = 0;
    for (const auto i : fem.locally_owned_dofs())
      {
        const auto &x = fem.support_point(i);
        const double e = exact({{x[0], x[1], x[2]}}, int(fem.dof_component(i)));
        // Core-interior nodes are not unknowns (w_F = 0 there).
        if (problem.weights().zone({{x[0] + 1e-7, x[1] + 1e-7, x[2] + 1e-7}}) == OverlapWeights::Zone::core &&
            problem.weights().zone({{x[0] - 1e-7, x[1] - 1e-7, x[2] - 1e-7}}) == OverlapWeights::Zone::core)
          continue;
        err = std::max(err, std::abs(fem.solution()(i) - e));
        scale = std::max(scale, std::abs(e));
      }
    if (problem.is_root())
      for (std::size_t s = 0; s < lat.n_spheres(); ++s)
        for (int c = 0; c < 3; ++c)
          {
            const double e = exact(lat.reference_position(s), c);
            err = std::max(err, std::abs(ud.component(c)[s] - e));
            scale = std::max(scale, std::abs(e));
          }
    err = dealii::Utilities::MPI::max(err, MPI_COMM_WORLD);
    scale = dealii::Utilities::MPI::max(scale, MPI_COMM_WORLD);
    out.displacement_error = err / scale;
    return out;
  }
} // namespace

TEST(CouplingPatch, LinearisedLatticeIsExactWithoutGhostForces)
{
  for (auto profile : {CouplingSettings::Profile::linear, CouplingSettings::Profile::smooth})
    {
      const PatchOutcome p = patch_test(HybridStaticSolver::Lattice::linearised, profile, 1e-3);
      std::printf("patch test (linearised lattice, %s): %zu spheres, %zu tied; residual at the exact field / "
                  "typical nodal force = %.3e; solved: displacement error %.3e, residual %.3e\n",
                  profile == CouplingSettings::Profile::linear ? "linear" : "smooth", p.n_spheres, p.n_tied,
                  p.residual_exact, p.displacement_error, p.residual_solved);
      EXPECT_LT(p.residual_exact, 1e-10);
      EXPECT_LT(p.displacement_error, 1e-8);
    }
}

TEST(CouplingPatch, NonlinearLatticeAgreesToOrderOfTheStrain)
{
  // The objective lattice is geometrically nonlinear, the FE is not: at strain e they differ at
  // O(e) relative. Small strain: the coupling itself adds nothing.
  for (double amplitude : {1e-3, 1e-6})
    {
      const PatchOutcome p = patch_test(HybridStaticSolver::Lattice::nonlinear, CouplingSettings::Profile::linear, amplitude);
      std::printf("patch test (nonlinear lattice, strain %.0e): residual at the exact field / typical nodal force = "
                  "%.3e; solved: displacement error %.3e\n",
                  amplitude, p.residual_exact, p.displacement_error);
      EXPECT_LT(p.residual_exact, 3 * amplitude);
      EXPECT_LT(p.displacement_error, 3 * amplitude);
    }
}

TEST(CouplingPatch, QuadraticElementsLeaveGhostForces)
{
  // Q2: the lattice sees a triquadratic field through its trilinear cubes, so the exactness of the
  // Q1 case (docs/coupling.md) is lost: measured 14% of the largest support reaction at the exact
  // field, 0.17% in the solved displacement. The bound is what the plate test can tolerate.
  const PatchOutcome p = patch_test(HybridStaticSolver::Lattice::linearised, CouplingSettings::Profile::linear, 1e-3, 2);
  std::printf("patch test with Q2 (linearised lattice): residual at the exact field / typical nodal force = %.3e; "
              "solved: displacement error %.3e\n",
              p.residual_exact, p.displacement_error);
  EXPECT_LT(p.displacement_error, 1e-2);
}
