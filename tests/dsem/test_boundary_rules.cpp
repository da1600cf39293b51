// The boundary rules that refine the cell rule for thin plates: the through-thickness
// calibration (PlateCellProblem) and the reconstruction of the seed's per-class rule, and their
// effect on a clamped plate.
#include "DsemTestSupport.h"
#include "dsem/calibration/PlateCellProblem.h"
#include "dsem/calibration/SeedClassCalibration.h"
#include "dsem/calibration/StiffnessCalibration.h"
#include "dsem/solvers/StaticNewtonSolver.h"
#include "dsem/system/DsemSystem.h"

#include <gtest/gtest.h>

#include <cstdio>

using namespace dsem;

TEST(PlateCellProblem, CellRuleMembraneIsExactAndBendingTooStiff)
{
  for (double nu : {0.0, 0.2, 0.3, 0.45})
    {
      double previous = 1e9;
      for (unsigned int m : {3u, 5u, 9u})
        {
          const double L = 1e-3, E = 200e9;
          const PlateCellProblem plate(m, L, StiffnessCalibration::interior(E, nu, L, StiffnessModel::objective), E, nu);
          const auto A = plate.membrane_moduli(), D = plate.bending_moduli();
          const double A0 = plate.continuum_membrane_stiffness(), D0 = plate.continuum_bending_stiffness();
          EXPECT_NEAR(A[0] / A0, 1.0, 1e-12);
          EXPECT_NEAR(A[1], nu * A0, 1e-12 * A0);
          EXPECT_NEAR(A[2] / (0.5 * (1 - nu) * A0), 1.0, 1e-12);
          // Bending is too stiff (the outer layers' springs act as a trapezoid rule) and
          // converges to the continuum value with more layers.
          EXPECT_GE(D[0] / D0, 1.0);
          EXPECT_LT(D[0] / D0, previous);
          previous = D[0] / D0;
          std::printf("cell rule, nu = %.2f, %u layers: D11 / D = %.4f\n", nu, m, D[0] / D0);
        }
      EXPECT_LT(previous, 1.02);
    }
}

TEST(PlateCellProblem, CalibrationMakesMembraneAndBendingExact)
{
  for (double nu : {0.2, 0.3, 0.33})
    for (unsigned int m : {3u, 5u, 9u})
      {
        const double L = 1e-3, E = 200e9;
        const PlateCellProblem plate(m, L, StiffnessCalibration::interior(E, nu, L, StiffnessModel::objective), E, nu);
        const PlateCellProblem::Factors f = plate.calibrated_layer_factors();
        ASSERT_EQ(f.size(), m);
        for (unsigned int k = 0; k < m; ++k)
          {
            EXPECT_GT(f[k].edge, 0);
            EXPECT_GT(f[k].diagonal, 0);
            EXPECT_DOUBLE_EQ(f[k].edge, f[m - 1 - k].edge); // symmetric through the thickness
          }
        const auto A = plate.membrane_moduli(f), D = plate.bending_moduli(f);
        const double A0 = plate.continuum_membrane_stiffness(), D0 = plate.continuum_bending_stiffness();
        EXPECT_NEAR(A[0] / A0, 1.0, 1e-10);
        EXPECT_NEAR(A[1] / (nu * A0), 1.0, 1e-10);
        EXPECT_NEAR(A[2] / (0.5 * (1 - nu) * A0), 1.0, 1e-10);
        EXPECT_NEAR(D[0] / D0, 1.0, 1e-10);
        EXPECT_NEAR(D[2] / (0.5 * (1 - nu) * D0), 1.0, 1e-10);
        // D12 is not matched; it stays close (within 4.2% at 3 layers and nu = 0.3, 25% at 0.2).
        const double d12 = D[1] / (nu * D0);
        std::printf("calibrated, nu = %.2f, %u layers: surface factors %.4f / %.4f, inner %.4f / %.4f, "
                    "D12 / (nu D) = %.4f\n",
                    nu, m, f[0].edge, f[0].diagonal, f[m / 2].edge, f[m / 2].diagonal, d12);
        EXPECT_LT(std::abs(d12 - 1), nu >= 0.3 ? 0.05 : 0.26);
      }
}

TEST(SeedClassCalibration, InteriorIsOneAndBoundaryClassesAreStiffened)
{
  for (GeometryConvention convention : {GeometryConvention::filled, GeometryConvention::centres})
    {
      const double L = 1e-3, E = 200e9, nu = 0.3;
      const auto f = SeedClassCalibration::class_factors(StiffnessCalibration::interior(E, nu, L, StiffnessModel::objective),
                                                         StiffnessModel::objective, L, E, nu, convention);
      EXPECT_NEAR(f[0], 1.0, 1e-12);
      if (convention == GeometryConvention::filled)
        {
          // A filled boundary sphere owns a full cube but keeps fewer bonds: factors > 1, growing
          // from surface to corner.
          EXPECT_GT(f[1], 1.0);
          EXPECT_GT(f[2], f[1]);
          EXPECT_GT(f[3], f[2]);
        }
      std::printf("seed class factors (%s): surface %.4f, edge %.4f, corner %.4f\n",
                  convention == GeometryConvention::filled ? "filled" : "centres", f[1], f[2], f[3]);
    }
}

TEST(BoundaryRules, ClampedPlateDeflectionOrdersAsTheirBendingStiffness)
{
  // Clamped square plate a = 120 mm, t = 6 mm, 1 MPa, elastic; centre deflection over the
  // Kirchhoff value 0.00126 q a^4 / D (the 3D solution lies a few per cent above it).
  const double a = 0.12, t = 0.006, E = 200e9, nu = 0.3, q = 1e6;
  const double kirchhoff = 0.00126 * q * a * a * a * a / (E * t * t * t / (12 * (1 - nu * nu)));
  auto deflection = [&](BoundaryRule rule) {
    Model m;
    m.material.young_modulus = E;
    m.material.poisson_ratio = nu;
    m.geometry.size = {{a, a, t}};
    for (const char *face : {"x-", "x+", "y-", "y+"})
      {
        Constraint c;
        c.region = Region::parse(face);
        c.components = {{true, true, true}};
        m.constraints.push_back(c);
      }
    PressureLoad p;
    p.face = Region::parse("z+");
    p.value = TimeFunction::constant(q);
    m.loads.pressures.push_back(p);
    DsemSettings settings;
    settings.layers = 3;
    settings.boundary_rule = rule;
    DsemSystem system(m, settings);
    StaticNewtonSolver solver(system);
    VectorField u(system.n_spheres());
    solver.solve(1.0, u);
    return -u.z[system.select(Region::parse("point(0.06, 0.06, 0.006)"), "centre")[0]] / kirchhoff;
  };
  const double uniform = deflection(BoundaryRule::uniform), cell = deflection(BoundaryRule::cell),
               calibrated = deflection(BoundaryRule::calibrated);
  std::printf("3-layer clamped plate, w / w_Kirchhoff: uniform %.4f, cell %.4f, calibrated %.4f\n", uniform, cell,
              calibrated);
  EXPECT_LT(uniform, cell);
  EXPECT_LT(cell, calibrated);
  EXPECT_NEAR(cell, 1 / 1.275, 0.03); // the cell rule's D11 is 1.275 D at 3 layers
  EXPECT_GT(calibrated, 1.0);
  EXPECT_LT(calibrated, 1.06);
}
