// Hybrid clamped plate (reduced size of data/scenes/hybrid_clamped_plate.prm): a = 0.12 m,
// t = 0.006 m, steel, uniform pressure, elastic; a DSEM patch of 5 sphere layers (calibrated
// boundary rule) at the centre, Q2 FE elsewhere. Against the full-FEM solution on the same mesh:
// centre deflection within 2%, and the deflection along the centre line without a jump or kink
// through the overlap beyond 1%.
#include "coupling/HybridProblem.h"
#include "coupling/HybridStaticSolver.h"
#include "fem/StaticSolver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace
{
  using coupling::CouplingSettings;
  using coupling::HybridProblem;
  using coupling::HybridStaticSolver;

  constexpr double a = 0.12, t = 0.006, q = 1e6;

  dsem::Model clamped_plate()
  {
    dsem::Model m;
    m.material.young_modulus = 200e9;
    m.material.poisson_ratio = 0.3;
    m.material.density = 7850;
    m.geometry.size = {{a, a, t}};
    for (const char *face : {"x-", "x+", "y-", "y+"})
      {
        dsem::Constraint c;
        c.region = dsem::Region::parse(face);
        c.type = dsem::Constraint::Type::fixed;
        c.components = {{true, true, true}};
        for (auto &v : c.value)
          v = dsem::TimeFunction::constant(0.0);
        m.constraints.push_back(c);
      }
    dsem::PressureLoad p;
    p.face = dsem::Region::parse("z+");
    p.value = dsem::TimeFunction{"q*t", [](double s) { return q * s; }};
    m.loads.pressures.push_back(p);
    m.analysis.n_load_steps = 1;
    m.analysis.end_time = 1;
    return m;
  }

  fem::FemSettings plate_mesh()
  {
    fem::FemSettings fs;
    fs.degree = 2;
    fs.subdivisions = {{16, 16, 2}}; // h = 7.5 mm = 5 L
    return fs;
  }

  // Points along the centre line y = a/2 on the mid-surface, one per lattice spacing.
  std::vector<std::array<double, 3>> centre_line(double spacing)
  {
    std::vector<std::array<double, 3>> p;
    const int n = static_cast<int>(std::lround(a / spacing));
    for (int i = 0; i <= n; ++i)
      p.push_back({{i * spacing, a / 2, t / 2}});
    return p;
  }

  struct ProfileCheck
  {
    double centre_error = 0; // |w_h - w_ref| / |w_ref| at the centre
    double deviation = 0;    // max |w_h - w_ref| / max |w_ref| along the line
    double jump = 0;         // max |dw_h - dw_ref| between neighbours / max |w_ref|
    double kink = 0;         // max |d2w_h - d2w_ref| (slope change) / max |slope_ref|
  };

  ProfileCheck compare(const std::vector<double> &w, const std::vector<double> &ref, double dx)
  {
    ProfileCheck c;
    const std::size_t n = w.size(), mid = n / 2;
    double w_max = 0, s_max = 0;
    for (std::size_t i = 0; i < n; ++i)
      w_max = std::max(w_max, std::abs(ref[i]));
    for (std::size_t i = 0; i + 1 < n; ++i)
      s_max = std::max(s_max, std::abs(ref[i + 1] - ref[i]) / dx);
    c.centre_error = std::abs(w[mid] - ref[mid]) / std::abs(ref[mid]);
    for (std::size_t i = 0; i < n; ++i)
      c.deviation = std::max(c.deviation, std::abs(w[i] - ref[i]) / w_max);
    for (std::size_t i = 0; i + 1 < n; ++i)
      c.jump = std::max(c.jump, std::abs((w[i + 1] - w[i]) - (ref[i + 1] - ref[i])) / w_max);
    for (std::size_t i = 1; i + 1 < n; ++i)
      {
        const double kink_h = (w[i + 1] - 2 * w[i] + w[i - 1]) / dx;
        const double kink_r = (ref[i + 1] - 2 * ref[i] + ref[i - 1]) / dx;
        c.kink = std::max(c.kink, std::abs(kink_h - kink_r) / s_max);
      }
    return c;
  }
} // namespace

TEST(CouplingPlate, ClampedPlateMatchesFullFem)
{
  const dsem::Model model = clamped_plate();
  const double L = t / 4;
  const auto line = centre_line(L);

  // Full-FEM reference on the same mesh.
  std::vector<double> reference;
  {
    fem::SolidMechanicsProblem fem(model, plate_mesh(), MPI_COMM_WORLD);
    fem.setup();
    fem::StaticSolver solver(fem);
    solver.advance_to(1.0);
    std::vector<dealii::Point<3>> p;
    for (const auto &x : line)
      p.emplace_back(x[0], x[1], x[2]);
    for (const auto &u : fem.displacement_at(p))
      reference.push_back(u[2]);
  }

  dsem::DsemSettings ds;
  ds.layers = 5;
  ds.boundary_rule = dsem::BoundaryRule::calibrated;
  CouplingSettings cs;
  cs.dsem_lower = {{0.03, 0.03, 0}};
  cs.dsem_upper = {{0.09, 0.09, t}}; // 8 cells: a 2-cell band and a 4-cell core
  cs.dsem_region_text = "box(0.03, 0.03, 0, 0.09, 0.09, 0.006)";
  cs.overlap_width = 0.015;
  for (auto lattice : {HybridStaticSolver::Lattice::linearised, HybridStaticSolver::Lattice::nonlinear})
    {
      HybridProblem problem(model, plate_mesh(), ds, cs, MPI_COMM_WORLD);
      HybridStaticSolver solver(problem, lattice);
      const auto report = solver.solve(1.0);
      std::vector<double> w;
      for (const auto &u : problem.displacement_at(line))
        w.push_back(u[2]);
      const ProfileCheck c = compare(w, reference, L);
      std::printf("hybrid clamped plate (%s lattice, %zu spheres, %zu unknowns, %u iterations, residual %.1e): "
                  "centre w = %.6e (full FEM %.6e), error %.3f%%; along the centre line: deviation %.3f%%, "
                  "jump %.3f%%, kink %.3f%%\n",
                  lattice == HybridStaticSolver::Lattice::linearised ? "linearised" : "nonlinear",
                  problem.dsem().n_spheres(), solver.n_unknowns(), report.iterations, report.residual,
                  w[w.size() / 2], reference[w.size() / 2], 100 * c.centre_error, 100 * c.deviation, 100 * c.jump,
                  100 * c.kink);
      EXPECT_LT(c.centre_error, 0.02);
      EXPECT_LT(c.jump, 0.01);
      EXPECT_LT(c.kink, 0.01);
    }
}

TEST(CouplingPlate, ElastoplasticClampedPlateAgainstFullFem)
{
  // J2, sigma_y = 250 MPa, perfectly plastic; pressure to 4 MPa in 2 steps: the clamped edges
  // yield, in the FE part, the lattice at the centre stays elastic. Centre deflection against full
  // FEM. (At 6 MPa the lattice yields too and the hybrid is 5.6% stiffer than full FEM, the full
  // DSEM plate 19.7%: the lattice's own J2 in a 5-layer plate, see docs/coupling.md.)
  dsem::Model model = clamped_plate();
  model.material.plasticity = dsem::PlasticityModel::j2;
  model.material.yield_stress = 250e6;
  model.material.hardening_modulus = 0;
  const double q_max = 4e6;
  model.loads.pressures.front().value = dsem::TimeFunction{"q*t", [q_max](double s) { return q_max * s; }};
  const std::vector<dealii::Point<3>> centre{dealii::Point<3>(a / 2, a / 2, t / 2)};
  const unsigned int n_steps = 2;
  std::vector<double> reference;
  {
    fem::SolidMechanicsProblem fem(model, plate_mesh(), MPI_COMM_WORLD);
    fem.setup();
    fem::StaticSolver solver(fem);
    for (unsigned int k = 1; k <= n_steps; ++k)
      {
        solver.advance_to(double(k) / n_steps);
        reference.push_back(fem.displacement_at(centre)[0][2]);
      }
  }
  dsem::DsemSettings ds;
  ds.layers = 5;
  ds.boundary_rule = dsem::BoundaryRule::calibrated;
  CouplingSettings cs;
  cs.dsem_lower = {{0.03, 0.03, 0}};
  cs.dsem_upper = {{0.09, 0.09, t}};
  cs.dsem_region_text = "box(0.03, 0.03, 0, 0.09, 0.09, 0.006)";
  cs.overlap_width = 0.015;
  cs.max_iterations = 100;
  HybridProblem problem(model, plate_mesh(), ds, cs, MPI_COMM_WORLD);
  HybridStaticSolver solver(problem, HybridStaticSolver::Lattice::nonlinear);
  double worst = 0;
  for (unsigned int k = 1; k <= n_steps; ++k)
    {
      const auto report = solver.solve(double(k) / n_steps);
      const double w = problem.displacement_at({{{a / 2, a / 2, t / 2}}})[0][2];
      const double error = std::abs(w - reference[k - 1]) / std::abs(reference[k - 1]);
      worst = std::max(worst, error);
      const auto &eps = solver.lattice_state().equivalent_plastic_strain;
      double eps_max = 0;
      std::size_t n_plastic = 0;
      for (double e : eps)
        eps_max = std::max(eps_max, e), n_plastic += e > 0 ? 1 : 0;
      std::printf("elastoplastic hybrid plate, q = %.1f MPa: %u iterations (residual %.1e), centre w = %.6e (full FEM "
                  "%.6e), error %.3f%%; lattice: %zu plastic spheres, max equivalent plastic strain %.2e\n",
                  q_max * k / n_steps / 1e6, report.iterations, report.residual, w, reference[k - 1], 100 * error,
                  n_plastic, eps_max);
    }
  EXPECT_LT(worst, 0.02);
}
