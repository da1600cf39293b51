// Extreme cases (issue 9): each either runs stably and right or stops with a clear message; none
// crashes or produces non-finite numbers.
#include "../dsem/DsemTestSupport.h"
#include "../scene/CommandRunner.h"
#include "dsem/base/InputError.h"
#include "dsem/base/RunFailure.h"
#include "dsem/integrators/ExplicitIntegrator.h"
#include "dsem/solvers/StaticNewtonSolver.h"
#include "dsem/system/DsemSystem.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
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

  // Uniaxial stress on a block by a prescribed end displacement; returns the apparent E and nu.
  std::pair<double, double> uniaxial(Model m, const DsemSettings &settings, double strain)
  {
    const double Lx = m.geometry.size[0], Ly = m.geometry.size[1], Lz = m.geometry.size[2];
    m.constraints.push_back(fixed("x-", {{true, false, false}}));
    m.constraints.push_back(fixed("box(0, 0, 0, 0, 0, 1)", {{false, true, false}}));
    m.constraints.push_back(fixed("box(0, 0, 0, 0, 1, 0)", {{false, false, true}}));
    Constraint pull;
    pull.region = Region::parse("x+");
    pull.type = Constraint::Type::displacement;
    pull.components = {{true, false, false}};
    pull.value[0] = TimeFunction::constant(strain * Lx);
    m.constraints.push_back(pull);
    DsemSystem system(m, settings);
    StaticNewtonSolver solver(system);
    VectorField u(system.n_spheres());
    solver.solve(1.0, u);
    const double F = solver.reaction(1.0, u, system.select(Region::parse("x+"), "x+"))[0];
    double uy = 0;
    const auto side = system.select(Region::parse("y+"), "y+");
    for (std::size_t s : side)
      uy += u.y[s] / side.size();
    return {F / (Ly * Lz) / strain, -(uy / Ly) / strain};
  }

  std::string scene(const std::string &name, const std::string &text)
  {
    const fs::path p = fs::temp_directory_path() / ("dsemfem_extreme_" + name + ".prm");
    std::ofstream(p) << text;
    return p.string();
  }
} // namespace

TEST(ExtremeCases, NearIncompressibleAndZeroPoissonRatioRunRight)
{
  for (double nu : {0.0, 0.49})
    {
      const double L = 1e-3;
      const auto [E, nu_apparent] = uniaxial(dsem_test::box_model({{8, 5, 5}}, L, 200e9, nu),
                                             dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L), 1e-6);
      EXPECT_NEAR(E / 200e9, 1.0, 0.01) << nu;
      EXPECT_NEAR(nu_apparent, nu, 0.01) << nu;
      // And explicit dynamics with the automatic step stays stable.
      Model m = dsem_test::box_model({{8, 5, 5}}, L, 200e9, nu);
      m.analysis.type = Analysis::Type::dynamic;
      DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
      VectorField v(system.n_spheres());
      for (std::size_t s = 0; s < system.n_spheres(); ++s)
        v.x[s] = 0.01 * std::sin(0.7 * s);
      ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), Damping::none);
      integrator.initialize(0.0, VectorField(), v);
      EXPECT_NO_THROW(for (int k = 0; k < 2000; ++k) integrator.step()) << nu;
      EXPECT_LT(integrator.energies().relative_balance_error(), 1e-6);
    }
}

TEST(ExtremeCases, StiffnessContrastOfOneMillion)
{
  // Half the bar 1e6 times stiffer: the compliance is that of the soft half (series springs).
  const double L = 1e-3;
  Model m = dsem_test::box_model({{21, 5, 5}}, L, 200e9, 0.3);
  StiffnessRegion stiff;
  stiff.region = Region::parse("box(0.0100001, -1, -1, 1, 1, 1)");
  stiff.factor = 1e6;
  m.stiffness_regions.push_back(stiff);
  const auto [E, nu] = uniaxial(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L), 1e-6);
  // Series: E_apparent = Lx / (Lx/2 / E + Lx/2 / (1e6 E)) = 2 E / (1 + 1e-6); the soft half sees
  // the strain of both halves except where the stiff half restrains its lateral contraction.
  std::printf("stiffness contrast 1e6: apparent E = %.4g GPa (series estimate %.4g GPa)\n", E / 1e9, 2 * 200.0);
  EXPECT_TRUE(std::isfinite(E));
  EXPECT_NEAR(E / (2 * 200e9), 1.0, 0.05);
  // Explicit: the bound sees the stiff region; a kicked run stays finite and stable.
  m.analysis.type = Analysis::Type::dynamic;
  DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
  Model soft = m;
  soft.stiffness_regions.clear();
  const DsemSystem uniform(soft, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
  EXPECT_NEAR(system.time_step_bound() / uniform.time_step_bound(), 1e-3, 2e-4); // sqrt(1e6)
  VectorField v(system.n_spheres());
  for (std::size_t s = 0; s < system.n_spheres(); ++s)
    v.z[s] = 0.01 * std::cos(1.3 * s);
  ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), Damping::none);
  integrator.initialize(0.0, VectorField(), v);
  EXPECT_NO_THROW(for (int k = 0; k < 3000; ++k) integrator.step());
  EXPECT_LT(integrator.energies().relative_balance_error(), 1e-6);
}

TEST(ExtremeCases, TwoLayerPlateRunsAndCalibratedRuleRefusesIt)
{
  const double a = 0.04, t = 0.002;
  Model m;
  m.geometry.size = {{a, a, t}};
  for (const char *face : {"x-", "x+", "y-", "y+"})
    m.constraints.push_back(fixed(face, {{true, true, true}}));
  PressureLoad p;
  p.face = Region::parse("z+");
  p.value = TimeFunction::constant(1e6);
  m.loads.pressures.push_back(p);
  DsemSettings settings;
  settings.layers = 2;
  DsemSystem system(m, settings);
  StaticNewtonSolver solver(system);
  VectorField u(system.n_spheres());
  solver.solve(1.0, u);
  const double w = -u.z[system.select(Region::parse("point(0.02, 0.02, 0.002)"), "c")[0]];
  EXPECT_TRUE(std::isfinite(w));
  EXPECT_GT(w, 0.0);
  settings.boundary_rule = BoundaryRule::calibrated;
  EXPECT_THROW(DsemSystem(m, settings), InputError);
}

TEST(ExtremeCases, LoadBeyondPlasticCollapseIsReportedAsCollapse)
{
  // A J2 bar pulled by a force of twice its limit load sigma_y A.
  const auto file = scene("collapse", R"(
set modules = dsem
subsection Material
  set plasticity = j2
  set yield stress = 250e6
end
subsection Geometry
  set size = 0.02, 0.005, 0.005
end
subsection Boundary conditions
  set constraints = x- : fixed
end
subsection Loads
  set forces = x+ : 2 * 250e6 * 2.5e-5 * t, 0, 0
end
subsection Analysis
  set load steps = 8
end
subsection DSEM
  set sphere radius = 0.0005
end
)");
  const fs::path out = fs::temp_directory_path() / "dsemfem_extreme_collapse";
  fs::remove_all(out);
  const auto r = dsemfem_test::run_dsemfem("run " + file + " --quiet --out " + out.string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("plastic collapse"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("nan"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

TEST(ExtremeCases, LoadStepAcrossFirstYieldIsCutBackNotReportedAsCollapse)
{
  // A thin j2 cantilever (3 layers, calibrated) whose tip is displaced 1.2 mm in 6 steps: Newton
  // loses its way in the fifth step, just past first yield (about 51 N of tip force), although
  // the limit load M_p / L = 62.5 N is not reached; that used to stop the run as "plastic
  // collapse". Cut in halves the step converges, and the tip force at 1.2 mm is the one of 48
  // steps (60.42 N) within 0.5%.
  const auto file = scene("first_yield", R"(
set modules = dsem
subsection Material
  set plasticity = j2
  set yield stress = 250e6
end
subsection Geometry
  set size = 0.04, 0.01, 0.002
end
subsection Boundary conditions
  set constraints = x- : fixed; x+ : displacement z = -0.0012*t
end
subsection Analysis
  set load steps = 6
end
subsection Output
  set reactions = tip : x+
end
subsection DSEM
  set layers = 3
  set boundary rule = calibrated
end
)");
  const fs::path out = fs::temp_directory_path() / "dsemfem_extreme_first_yield";
  fs::remove_all(out);
  const auto r = dsemfem_test::run_dsemfem("run " + file + " --quiet --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json summary = dsemfem_test::read_json(out / "summary.json");
  int cut_backs = 0;
  for (const auto &step : summary["load_steps"])
    {
      cut_backs += step.value("cut_backs", 0);
      EXPECT_LE(step["residual"].get<double>(), 1e-10 * step["force_scale"].get<double>());
    }
  EXPECT_GT(cut_backs, 0);
  EXPECT_NEAR(-summary["reactions"]["tip"][2].get<double>(), 60.42, 0.005 * 60.42);
}

TEST(ExtremeCases, CrackCuttingThePlateInTwo)
{
  const std::string body = R"(
set modules = dsem
subsection Geometry
  set size = 0.02, 0.01, 0.002
  set cracks = rectangle(0.0105, 0.005, 0.001, 1, 0, 0, 0, 1, 0, 1, 1)
end
subsection Boundary conditions
  set constraints = x- : fixed
end
subsection Loads
  set pressure = z+ : 1e5
end
subsection DSEM
  set sphere radius = 0.0005
end
)";
  // Static: the right half is free - a clear singular-system message, no summary.
  const fs::path out = fs::temp_directory_path() / "dsemfem_extreme_cut";
  fs::remove_all(out);
  auto r = dsemfem_test::run_dsemfem("run " + scene("cut_static", body) + " --quiet --out " + out.string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("not restrained"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  // Dynamic: the free half simply moves away under the pressure; finite energies.
  fs::remove_all(out);
  r = dsemfem_test::run_dsemfem("run " + scene("cut_dynamic", body) + " --quiet --out " + out.string() +
                                " --set \"Analysis/type = dynamic\" --set \"Analysis/end time = 2e-5\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_TRUE(std::isfinite(s["energies"]["kinetic"].get<double>()));
  EXPECT_LT(s["energies"]["balance_error_max"].get<double>(), 1e-3);
}

TEST(ExtremeCases, FreeFloatingBodyInAStaticSolve)
{
  Model m = dsem_test::box_model({{4, 4, 4}}, 1e-3, 200e9, 0.3);
  PressureLoad p;
  p.face = Region::parse("z+");
  p.value = TimeFunction::constant(1e6);
  m.loads.pressures.push_back(p);
  DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, 1e-3));
  StaticNewtonSolver solver(system);
  VectorField u(system.n_spheres());
  try
    {
      solver.solve(1.0, u);
      FAIL();
    }
  catch (const RunFailure &e)
    {
      EXPECT_NE(std::string(e.what()).find("not restrained against rigid-body motion"), std::string::npos) << e.what();
    }
}

TEST(ExtremeCases, ZeroOrNegativeDimensionsAreRefused)
{
  for (const char *size : {"0, 0.01, 0.01", "-0.01, 0.01, 0.01", "0.01, 0.01, -1e-9"})
    {
      const auto r = dsemfem_test::run_dsemfem("run " + dsemfem_test::scene_path("block_tension.prm") +
                                               " --set \"Geometry/size = " + size + "\" --out /tmp/dsemfem_extreme_size");
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find("Geometry/size"), std::string::npos) << r.output;
      EXPECT_FALSE(fs::exists("/tmp/dsemfem_extreme_size"));
    }
}
