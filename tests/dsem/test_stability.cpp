// Model stability: the assembled stiffness of a thin clamped strip (3 layers) has no negative
// eigenvalue with the objective model for 0 <= nu < 1/2; the classic springs at nu = 0.3 do.
#include "DsemTestSupport.h"
#include "dsem/bonds/TangentStiffness.h"
#include "dsem/base/InputError.h"
#include "dsem/solvers/StabilityAnalysis.h"
#include "dsem/system/DsemSystem.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cstdio>

using namespace dsem;

namespace
{
  // Eigenvalues of the stiffness of a strip 16 x 4 x 3 spheres clamped at x-, free dofs only,
  // scaled by the largest.
  Eigen::VectorXd strip_eigenvalues(StiffnessModel model, double nu)
  {
    const double L = 1e-3;
    Model m = dsem_test::box_model({{16, 4, 3}}, L, 200e9, nu);
    Constraint clamp;
    clamp.region = Region::parse("x-");
    clamp.components = {{true, true, true}};
    m.constraints.push_back(clamp);
    DsemSettings settings = dsem_test::settings(model, BoundaryRule::cell, L);
    settings.allow_unstable_model = true; // the point is to see the classic model's instability
    DsemSystem system(m, settings);
    const Eigen::MatrixXd K(TangentStiffness::assemble(system.stiffness(), VectorField(system.n_spheres())));
    std::vector<long> free;
    for (std::size_t dof = 0; dof < system.n_dofs(); ++dof)
      if (!system.is_constrained(dof))
        free.push_back(static_cast<long>(dof));
    Eigen::MatrixXd Kff(free.size(), free.size());
    for (std::size_t i = 0; i < free.size(); ++i)
      for (std::size_t j = 0; j < free.size(); ++j)
        Kff(i, j) = K(free[i], free[j]);
    const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Kff, Eigen::EigenvaluesOnly).eigenvalues();
    return lambda / lambda.cwiseAbs().maxCoeff();
  }
} // namespace

TEST(ModelStability, ObjectiveStripHasNoNegativeStiffness)
{
  for (double nu : {0.0, 0.2, 0.3, 0.45, 0.49})
    {
      const Eigen::VectorXd lambda = strip_eigenvalues(StiffnessModel::objective, nu);
      std::printf("objective nu = %.2f: smallest eigenvalue / largest = %.3e\n", nu, lambda.minCoeff());
      EXPECT_GT(lambda.minCoeff(), 0.0) << nu;
    }
}

TEST(ModelStability, ClassicSpringsAboveQuarterAreRefusedUnlessForced)
{
  Model m = dsem_test::box_model({{6, 4, 3}}, 1e-3, 200e9, 0.3);
  DsemSettings settings = dsem_test::settings(StiffnessModel::classic, BoundaryRule::cell, 1e-3);
  EXPECT_THROW(DsemSystem(m, settings), InputError);
  settings.allow_unstable_model = true;
  EXPECT_NO_THROW(DsemSystem(m, settings));
  m.material.poisson_ratio = 0.25; // at 1/4 the tangential springs vanish: allowed
  settings.allow_unstable_model = false;
  EXPECT_NO_THROW(DsemSystem(m, settings));
}

TEST(ModelStability, StabilityAnalysisGivesVerdictAndReasons)
{
  const double L = 1e-3;
  Model m = dsem_test::box_model({{12, 5, 3}}, L, 200e9, 0.3);
  Constraint clamp;
  clamp.region = Region::parse("x-");
  clamp.components = {{true, true, true}};
  m.constraints.push_back(clamp);
  const DsemSystem objective(m, dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, L));
  const StabilityAnalysis::Result good = StabilityAnalysis::analyse(objective);
  EXPECT_TRUE(good.stable);
  EXPECT_EQ(good.scene_negative_pivots, 0);
  EXPECT_EQ(good.strip_negative_eigenvalues, 0);
  EXPECT_GE(good.time_step_estimate, good.time_step_bound); // the bound is rigorous
  DsemSettings classic_settings = dsem_test::settings(StiffnessModel::classic, BoundaryRule::cell, L);
  classic_settings.allow_unstable_model = true;
  const DsemSystem classic(m, classic_settings);
  const StabilityAnalysis::Result bad = StabilityAnalysis::analyse(classic);
  EXPECT_FALSE(bad.stable);
  EXPECT_GT(bad.scene_negative_pivots, 0);
  EXPECT_GT(bad.strip_negative_eigenvalues, 0);
  EXPECT_GE(bad.reasons.size(), 2u);
}

TEST(ModelStability, ClassicStripAtNu03HasNegativeStiffness)
{
  const Eigen::VectorXd lambda = strip_eigenvalues(StiffnessModel::classic, 0.3);
  const long n_negative = (lambda.array() < 0).count();
  std::printf("classic nu = 0.30: %ld negative eigenvalues, smallest / largest = %.3e\n", n_negative, lambda.minCoeff());
  EXPECT_GT(n_negative, 0);
  // At nu = 0.2 the classic strip is stable (its tangential springs are positive).
  EXPECT_GT(strip_eigenvalues(StiffnessModel::classic, 0.2).minCoeff(), 0.0);
}
