// Measurements of DSEM states: interpolated displacements, section forces, plastic columns.
#include "DsemTestSupport.h"
#include "dsem/io/LatticeProbe.h"
#include "dsem/solvers/StaticNewtonSolver.h"
#include "dsem/system/DsemSystem.h"

#include <gtest/gtest.h>

using namespace dsem;

TEST(LatticeProbe, InterpolationIsExactForAffineFields)
{
  const double L = 1e-3;
  Model m = dsem_test::box_model({{5, 4, 3}}, L, 200e9, 0.3);
  DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
  const dsem_test::Matrix3 G{{{{1e-3, 2e-3, 0}}, {{0, -1e-3, 3e-3}}, {{4e-3, 0, 1e-3}}}};
  const VectorField u = dsem_test::affine_displacement(system.lattice(), G);
  const LatticeProbe probe(system);
  const std::vector<LatticeProbe::Point> points{{{0.0012, 0.0007, 0.0013}}, {{0.004, 0.003, 0.002}}, {{0, 0, 0}}};
  const auto values = probe.displacement_at(u, points);
  for (std::size_t p = 0; p < points.size(); ++p)
    for (int i = 0; i < 3; ++i)
      {
        double expected = 0;
        for (int j = 0; j < 3; ++j)
          expected += G[i][j] * points[p][j];
        EXPECT_NEAR(values[p][i], expected, 1e-15);
      }
}

TEST(LatticeProbe, SectionForceEqualsTheTransmittedLoad)
{
  // Uniaxial tension of a block: every cut normal to x carries the support reaction.
  for (double nu : {0.2, 0.3})
    {
      const double L = 1e-3;
      Model m = dsem_test::box_model({{8, 5, 4}}, L, 200e9, nu);
      Constraint roller;
      roller.region = Region::parse("x-");
      roller.components = {{true, false, false}};
      m.constraints.push_back(roller);
      Constraint line_y, line_z;
      line_y.region = Region::parse("box(0, 0, 0, 0, 0, 1)");
      line_y.components = {{false, true, false}};
      line_z.region = Region::parse("box(0, 0, 0, 0, 1, 0)");
      line_z.components = {{false, false, true}};
      m.constraints.push_back(line_y);
      m.constraints.push_back(line_z);
      RegionForce pull;
      pull.region = Region::parse("x+");
      pull.value = {{TimeFunction::constant(1000.0), TimeFunction::constant(0), TimeFunction::constant(0)}};
      m.loads.forces.push_back(pull);
      DsemSystem system(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
      StaticNewtonSolver solver(system);
      VectorField u(system.n_spheres());
      solver.solve(1.0, u);
      const LatticeProbe probe(system);
      for (double x : {0.0012, 0.0035, 0.0061})
        {
          const auto section = probe.section_force(u, solver.state(), 0, x, 1);
          EXPECT_NEAR(section.total[0], -1000.0, 1e-7 * 1000) << x; // the lower side pulls back
          EXPECT_NEAR(section.total[1], 0.0, 1e-7 * 1000);
          double sum = 0;
          for (const auto &f : section.distribution)
            sum += f[0];
          EXPECT_NEAR(sum, section.total[0], 1e-9 * 1000);
        }
    }
}
