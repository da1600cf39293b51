// What DistributedExplicitSolver refuses (one process, no MPI calls): every scene feature that is
// not distributed is an InputError naming its parameter and saying it runs on one MPI rank only;
// the supported ones (every damping and boundary rule, stiffness regions, cracks) pass.
#include "DsemTestSupport.h"

#include "dsem/base/InputError.h"
#include "dsem/parallel/DistributedExplicitSolver.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

using namespace dsem;

TEST(DistributedExplicit, RefusesFeaturesThatAreNotDistributed)
{
  Model base = dsem_test::box_model({{4, 4, 8}}, 0.01, 200e9, 0.3);
  base.analysis.type = Analysis::Type::dynamic;
  const DsemSettings settings = dsem_test::settings(StiffnessModel::objective, BoundaryRule::cell, 0.01);
  EXPECT_NO_THROW(DistributedExplicitSolver::check_supported(base, settings));
  {
    Model m = base;
    m.stiffness_regions.push_back({Region::parse("box(0, 0, 0, 0.01, 0.01, 0.01)"), 2});
    m.geometry.cracks.push_back(Crack::parse("slit(0.01, 0.01, 0.02, 0.01)"));
    EXPECT_NO_THROW(DistributedExplicitSolver::check_supported(m, settings));
  }
  for (const Damping d : {Damping::none, Damping::rayleigh, Damping::cundall, Damping::adaptive})
    {
      DsemSettings s = settings;
      s.damping = d;
      EXPECT_NO_THROW(DistributedExplicitSolver::check_supported(base, s));
    }
  for (const BoundaryRule rule : {BoundaryRule::uniform, BoundaryRule::cell, BoundaryRule::seed, BoundaryRule::calibrated})
    for (const StiffnessModel model : {StiffnessModel::objective, StiffnessModel::classic})
      EXPECT_NO_THROW(DistributedExplicitSolver::check_supported(base, dsem_test::settings(model, rule, 0.01)));

  const std::vector<std::pair<std::string, std::function<void(Model &, DsemSettings &)>>> refused{
    {"Analysis/type", [](Model &m, DsemSettings &) { m.analysis.type = Analysis::Type::static_solve; }},
    {"Material/plasticity", [](Model &m, DsemSettings &) { m.material.plasticity = PlasticityModel::j2; }},
    {"Material/plasticity", [](Model &m, DsemSettings &) { m.material.plasticity = PlasticityModel::spring; }},
    {"DSEM/Fracture/critical stretch", [](Model &, DsemSettings &s) { s.critical_stretch = 0.01; }},
    {"DSEM/Fracture/critical plastic strain", [](Model &, DsemSettings &s) { s.critical_plastic_strain = 0.1; }},
    {"DSEM/Contact/enabled", [](Model &, DsemSettings &s) { s.contact = true; }},
    {"Geometry/voids", [](Model &m, DsemSettings &) { m.geometry.voids.push_back(Region::parse("box(0, 0, 0, 0.01, 0.01, 0.01)")); }}};
  for (const auto &[parameter, change] : refused)
    {
      Model m = base;
      DsemSettings s = settings;
      change(m, s);
      try
        {
          DistributedExplicitSolver::check_supported(m, s);
          ADD_FAILURE() << parameter << " was not refused";
        }
      catch (const InputError &e)
        {
          EXPECT_EQ(e.parameter(), parameter);
          EXPECT_NE(std::string(e.what()).find("one MPI rank only"), std::string::npos) << e.what();
        }
    }
}
