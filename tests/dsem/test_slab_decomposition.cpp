// The slab decomposition of a lattice among MPI ranks (one process: pure arithmetic): owned plane
// ranges cover the lattice exactly once, ghost planes are the neighbours' outermost planes, index
// maps round-trip; and a slab's stiffness and forces on its owned spheres are those of the whole
// lattice (the cut planes are not free surfaces).
#include "DsemTestSupport.h"

#include "dsem/bonds/InternalForce.h"
#include "dsem/bonds/LatticeStiffness.h"
#include "dsem/calibration/StiffnessCalibration.h"
#include "dsem/parallel/SlabDecomposition.h"
#include "dsem/parallel/SlabLattice.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>

using namespace dsem;

TEST(SlabDecomposition, OwnedPlanesCoverTheLatticeOnceAndGhostsAreTheNeighboursPlanes)
{
  for (const CubicLattice::Index3 n : {CubicLattice::Index3{{4, 3, 9}}, CubicLattice::Index3{{3, 8, 4}},
                                       CubicLattice::Index3{{11, 5, 5}}, CubicLattice::Index3{{2, 2, 2}}})
    {
      const int axis = SlabDecomposition::choose_axis(n);
      EXPECT_EQ(n[axis], *std::max_element(n.begin(), n.end()));
      for (unsigned int ranks = 1; ranks <= static_cast<unsigned int>(n[axis]); ++ranks)
        {
          std::vector<int> owners(n[axis], 0);
          std::vector<int> sphere_owners(static_cast<std::size_t>(n[0]) * n[1] * n[2], 0);
          for (unsigned int r = 0; r < ranks; ++r)
            {
              const SlabDecomposition dec(n, ranks, r);
              ASSERT_EQ(dec.axis(), axis);
              ASSERT_LT(dec.first_owned_plane(), dec.end_owned_plane()) << "rank " << r << " of " << ranks;
              if (r > 0)
                EXPECT_EQ(dec.first_owned_plane(), SlabDecomposition(n, ranks, r - 1).end_owned_plane());
              for (int p = dec.first_owned_plane(); p < dec.end_owned_plane(); ++p)
                ++owners[p];
              // Local box: owned planes and the margin on inner sides only.
              EXPECT_EQ(dec.first_local_plane(), r == 0 ? 0 : std::max(0, dec.first_owned_plane() - 2));
              EXPECT_EQ(dec.end_local_plane(), r + 1 == ranks ? n[axis] : std::min(n[axis], dec.end_owned_plane() + 2));
              // Ghost planes: just outside the owned ones, owned by the neighbours.
              std::vector<int> expected;
              if (r > 0)
                expected.push_back(dec.first_owned_plane() - 1);
              if (r + 1 < ranks)
                expected.push_back(dec.end_owned_plane());
              EXPECT_EQ(dec.ghost_planes(), expected);
              if (r > 0)
                EXPECT_EQ(SlabDecomposition(n, ranks, r - 1).end_owned_plane() - 1, dec.first_owned_plane() - 1);
              // Index maps.
              std::size_t owned = 0;
              for (std::size_t s = 0; s < dec.n_local_spheres(); ++s)
                {
                  const auto g = dec.global_grid(s);
                  ASSERT_EQ(dec.local_index(g), s);
                  EXPECT_EQ(dec.global_index(s), static_cast<std::size_t>(g[0] + n[0] * (g[1] + n[1] * g[2])));
                  owned += dec.is_owned(s);
                }
              EXPECT_EQ(owned, dec.n_owned_spheres());
              for (std::size_t g : dec.owned_global_indices(r))
                ++sphere_owners[g];
              for (int p : dec.ghost_planes())
                for (std::size_t s : dec.plane_spheres(p))
                  EXPECT_EQ(dec.plane_of(s), p);
            }
          for (int p = 0; p < n[axis]; ++p)
            EXPECT_EQ(owners[p], 1) << "plane " << p << " with " << ranks << " ranks";
          for (int c : sphere_owners)
            ASSERT_EQ(c, 1);
        }
      EXPECT_THROW(SlabDecomposition(n, n[axis] + 1, 0), std::invalid_argument);
    }
  EXPECT_EQ(SlabDecomposition::choose_axis({{5, 5, 5}}), 2);
  EXPECT_EQ(SlabDecomposition::choose_axis({{5, 6, 6}}), 2);
  EXPECT_EQ(SlabDecomposition::choose_axis({{7, 6, 6}}), 0);
  EXPECT_EQ(SlabDecomposition::choose_axis({{7, 8, 6}}), 1);
}

namespace
{
  struct Case
  {
    StiffnessModel model;
    BoundaryRule rule;
    double nu;
  };

  // Largest difference between the slab's and the whole lattice's stiffness over the bonds and
  // cells touching the owned planes [first, end), and whether the other terms are zero.
  double stiffness_mismatch(const Case &c, const CubicLattice::Index3 &n, int axis, int first, int end, int margin,
                            bool &others_zero)
  {
    const double L = 0.01;
    const SpringConstants k = StiffnessCalibration::interior(200e9, c.nu, L, c.model);
    const CubicLattice::Point x0{{0.1, -0.2, 0.3}};
    CubicLattice whole(n, L, x0, GeometryConvention::centres);
    whole.create_bonds();
    const LatticeStiffness global(whole, k, c.model, c.rule);
    const int lo = std::max(0, first - margin), hi = std::min(n[axis], end + margin);
    const SlabLattice slab(axis, n, lo, hi, L, x0, GeometryConvention::centres, k, c.model, c.rule,
                           [&](int lowest, int highest, int) { return highest >= first && lowest < end; });
    const CubicLattice &local = slab.lattice();
    auto global_of = [&](std::size_t s) {
      auto g = local.grid_index(s);
      g[axis] += lo;
      return whole.index(g[0], g[1], g[2]);
    };
    double mismatch = 0; // relative, per value
    auto compare = [&](double a, double b) {
      const double scale = std::max(std::abs(a), std::abs(b));
      if (scale > 0)
        mismatch = std::max(mismatch, std::abs(a - b) / scale);
    };
    others_zero = true;
    for (std::size_t s = 0; s < local.n_spheres(); ++s)
      {
        const int p = slab.plane_of(s);
        for (int d = 0; d < CubicLattice::n_directions; ++d)
          {
            if (!local.has_bond(s, d))
              continue;
            const int q = p + CubicLattice::directions()[d][axis];
            const bool touches = std::max(p, q) >= first && std::min(p, q) < end;
            const std::size_t g = global_of(s);
            if (touches)
              {
                compare(slab.stiffness().normal(s, d), global.normal(g, d));
                compare(slab.stiffness().tangential(s, d), global.tangential(g, d));
              }
            else
              others_zero &= slab.stiffness().normal(s, d) == 0 &&
                             (c.model != StiffnessModel::classic || slab.stiffness().tangential(s, d) == 0);
          }
        if (!local.has_cell(s))
          continue;
        const std::size_t g = global_of(s);
        if (p + 1 >= first && p < end)
          {
            compare(slab.stiffness().volumetric(s), global.volumetric(g));
            for (int d = 0; d < CubicLattice::n_directions; ++d)
              compare(slab.stiffness().cell_tangential(s)[d], global.cell_tangential(g)[d]);
          }
        else
          others_zero &= slab.stiffness().cell_codes()[s] == 0;
      }
    return mismatch;
  }
} // namespace

TEST(SlabLattice, TermsTouchingOwnedPlanesHaveTheWholeLatticesStiffness)
{
  const std::vector<Case> cases{{StiffnessModel::objective, BoundaryRule::cell, 0.2},
                                {StiffnessModel::objective, BoundaryRule::uniform, 0.2},
                                {StiffnessModel::objective, BoundaryRule::cell, 0.3},
                                {StiffnessModel::classic, BoundaryRule::cell, 0.2},
                                {StiffnessModel::classic, BoundaryRule::uniform, 0.25}};
  for (const CubicLattice::Index3 n : {CubicLattice::Index3{{4, 3, 9}}, CubicLattice::Index3{{3, 8, 4}}})
    {
      const int axis = SlabDecomposition::choose_axis(n);
      for (const Case &c : cases)
        for (unsigned int ranks : {2u, 3u})
          for (unsigned int r = 0; r < ranks; ++r)
            {
              const SlabDecomposition dec(n, ranks, r);
              bool others_zero = false;
              EXPECT_EQ(stiffness_mismatch(c, n, axis, dec.first_owned_plane(), dec.end_owned_plane(),
                                           SlabDecomposition::margin, others_zero),
                        0.0)
                << "rank " << r << " of " << ranks << ", nu " << c.nu;
              EXPECT_TRUE(others_zero);
            }
    }
  // The second border plane matters: with one plane only, the cells next to the cut get the
  // tangential coefficients of a free surface (uniform rule, tangential cell terms at nu = 0.2).
  bool others_zero = false;
  EXPECT_GT(stiffness_mismatch({StiffnessModel::objective, BoundaryRule::uniform, 0.2}, {{4, 3, 9}}, 2, 3, 6, 1,
                               others_zero),
            0.1);
}

TEST(SlabLattice, ForcesOnOwnedSpheresAreTheWholeLatticesForces)
{
  const double L = 0.01;
  const CubicLattice::Index3 n{{5, 4, 10}};
  const CubicLattice::Point x0{{0, 0, 0}};
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1e-4 * L, 1e-4 * L);
  for (const Case &c : {Case{StiffnessModel::objective, BoundaryRule::cell, 0.2},
                        Case{StiffnessModel::objective, BoundaryRule::cell, 0.3},
                        Case{StiffnessModel::classic, BoundaryRule::uniform, 0.2}})
    {
      const SpringConstants k = StiffnessCalibration::interior(200e9, c.nu, L, c.model);
      CubicLattice whole(n, L, x0, GeometryConvention::centres);
      whole.create_bonds();
      const LatticeStiffness global(whole, k, c.model, c.rule);
      VectorField u(whole.n_spheres()), f(whole.n_spheres());
      for (std::size_t s = 0; s < whole.n_spheres(); ++s)
        u.set(s, {{uniform(random), uniform(random), uniform(random)}});
      InternalForce(global).compute(u, f);
      double f_max = 0;
      for (std::size_t s = 0; s < whole.n_spheres(); ++s)
        f_max = std::max({f_max, std::abs(f.x[s]), std::abs(f.y[s]), std::abs(f.z[s])});
      for (unsigned int r = 0; r < 3; ++r)
        {
          const SlabDecomposition dec(n, 3, r);
          const int first = dec.first_owned_plane(), end = dec.end_owned_plane();
          const SlabLattice slab(dec.axis(), n, dec.first_local_plane(), dec.end_local_plane(), L, x0,
                                 GeometryConvention::centres, k, c.model, c.rule,
                                 [&](int lowest, int highest, int) { return highest >= first && lowest < end; });
          VectorField ul(dec.n_local_spheres()), fl(dec.n_local_spheres());
          for (std::size_t s = 0; s < dec.n_local_spheres(); ++s)
            ul.set(s, u.at(dec.global_index(s)));
          slab.force().compute(ul, fl);
          double difference = 0;
          for (std::size_t s = 0; s < dec.n_local_spheres(); ++s)
            if (dec.is_owned(s))
              for (int d = 0; d < 3; ++d)
                difference = std::max(difference, std::abs(fl.component(d)[s] - f.component(d)[dec.global_index(s)]));
          EXPECT_LE(difference, 1e-14 * f_max) << "rank " << r << ", nu " << c.nu;
        }
    }
}
