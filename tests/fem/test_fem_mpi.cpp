// Run with mpirun -np 2: the plate problem on two ranks equals the same problem on one rank
// (each rank solves it alone on MPI_COMM_SELF) to 1e-8 relative -- elastic and plastic; and the
// linear buckling factors of a clamped strip (parallel ARPACK and MUMPS).
#include "fem/FemPostProcessor.h"
#include "fem/LinearBuckling.h"
#include "fem/SolidMechanicsProblem.h"
#include "fem/StaticSolver.h"
#include "tests/fem/FemTestModels.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>

using dealii::Point;
using dealii::Tensor;
using fem::FemSettings;
using fem::SolidMechanicsProblem;
using namespace fem_test;

namespace
{
  struct PlateResult
  {
    std::vector<Tensor<1, 3>> displacement;
    Tensor<1, 3> reaction;
    Tensor<1, 3> section;
    double max_plastic_strain;
    unsigned int n_cells_owned;
  };

  PlateResult solve_plate(MPI_Comm comm, bool plastic)
  {
    const double a = 0.12, t = 0.006;
    dsem::Model m = quarter_plate(a, t, plastic ? 6e6 : 1e6, true);
    if (plastic)
      m.material.plasticity = dsem::PlasticityModel::j2;
    FemSettings s;
    s.subdivisions = {{8, 8, 2}};
    s.newton_tolerance = 1e-12;
    SolidMechanicsProblem p(m, s, comm);
    p.setup();
    fem::StaticSolver solver(p);
    const int steps = plastic ? 3 : 1;
    for (int k = 1; k <= steps; ++k)
      solver.advance_to(double(k) / steps);
    std::vector<Point<3>> points;
    for (int i = 0; i <= 6; ++i)
      points.emplace_back(0.01 * i, 0.007 * i, t * (i % 3) / 2.0);
    fem::FemPostProcessor post(p);
    post.update();
    return {p.displacement_at(points), p.reaction_force(p.reaction_regions()[0]), post.section_force(0, 0.03),
            post.max_plastic_strain(), p.triangulation().n_locally_owned_active_cells()};
  }

  void compare(bool plastic)
  {
    ASSERT_EQ(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD), 2u) << "run with mpirun -np 2";
    const PlateResult two = solve_plate(MPI_COMM_WORLD, plastic);
    const PlateResult one = solve_plate(MPI_COMM_SELF, plastic);
    EXPECT_GT(two.n_cells_owned, 0u);
    EXPECT_LT(two.n_cells_owned, one.n_cells_owned) << "the mesh must really be split";
    double scale = 0, difference = 0;
    for (std::size_t i = 0; i < one.displacement.size(); ++i)
      {
        scale = std::max(scale, one.displacement[i].norm());
        difference = std::max(difference, (one.displacement[i] - two.displacement[i]).norm());
      }
    EXPECT_LT(difference / scale, 1e-8);
    EXPECT_LT((one.reaction - two.reaction).norm() / one.reaction.norm(), 1e-8);
    EXPECT_LT((one.section - two.section).norm() / one.section.norm(), 1e-8);
    if (plastic)
      {
        EXPECT_GT(one.max_plastic_strain, 0.0);
        EXPECT_NEAR(two.max_plastic_strain / one.max_plastic_strain, 1.0, 1e-8);
      }
    std::cout << "[ measured ] rank " << dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD)
              << (plastic ? " plastic" : " elastic") << ": max |u_2 - u_1| / max |u_1| = " << difference / scale
              << std::endl;
  }
} // namespace

TEST(FemMpi, ElasticPlateOnTwoRanksEqualsOneRank) { compare(false); }

TEST(FemMpi, PlasticPlateOnTwoRanksEqualsOneRank) { compare(true); }

namespace
{
  std::vector<double> strip_buckling_factors(MPI_Comm comm, unsigned int &n_cells_owned)
  {
    dsem::Model m = steel();
    m.geometry.size = {{0.1, 0.04, 0.002}};
    fix(m, "x-", {{true, true, true}});
    fix(m, "x+", {{false, true, true}});
    displace(m, "x+", 0, [](double t) { return -1e-4 * t; });
    FemSettings s;
    s.subdivisions = {{20, 8, 1}};
    SolidMechanicsProblem p(m, s, comm);
    p.setup();
    fem::FemSettings::Buckling settings;
    settings.n_modes = 3;
    fem::LinearBuckling buckling(p, settings);
    buckling.compute_prestress();
    buckling.solve();
    std::vector<double> factors;
    for (const auto &mode : buckling.modes())
      factors.push_back(mode.factor);
    n_cells_owned = p.triangulation().n_locally_owned_active_cells();
    return factors;
  }
} // namespace

TEST(FemMpi, BucklingFactorsOnTwoRanksEqualOneRank)
{
  ASSERT_EQ(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD), 2u) << "run with mpirun -np 2";
  unsigned int cells_two = 0, cells_one = 0;
  const std::vector<double> two = strip_buckling_factors(MPI_COMM_WORLD, cells_two);
  const std::vector<double> one = strip_buckling_factors(MPI_COMM_SELF, cells_one);
  EXPECT_LT(cells_two, cells_one) << "the mesh must really be split";
  ASSERT_EQ(one.size(), 3u);
  ASSERT_EQ(two.size(), 3u);
  for (unsigned int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(two[k] / one[k], 1.0, 1e-8) << "mode " << k + 1;
      std::cout << "[ measured ] buckling factor " << k + 1 << ": 1 rank " << one[k] << ", |2 ranks / 1 rank - 1| = "
                << std::abs(two[k] / one[k] - 1) << std::endl;
    }
}
