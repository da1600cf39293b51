// Lattice topology: neighbour counts 18/13/9/6, class counts and bond/cell counts on boxes.
#include "dsem/lattice/CubicLattice.h"

#include <gtest/gtest.h>

using dsem::CubicLattice;
using dsem::SphereClass;

namespace
{
  CubicLattice make(int nx, int ny, int nz)
  {
    CubicLattice lattice({{nx, ny, nz}}, 1.0, {{0, 0, 0}}, dsem::GeometryConvention::centres);
    lattice.create_bonds();
    return lattice;
  }
} // namespace

TEST(CubicLattice, NeighbourAndClassCountsOnBoxes)
{
  for (const auto &n : std::vector<std::array<int, 3>>{{2, 2, 2}, {3, 3, 3}, {2, 5, 3}, {6, 5, 4}, {9, 7, 3}, {4, 4, 12}})
    {
      const CubicLattice lattice = make(n[0], n[1], n[2]);
      const long a = n[0] - 2, b = n[1] - 2, c = n[2] - 2;
      std::array<long, 5> count{};
      for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
        {
          const auto g = lattice.grid_index(s);
          int n_on_faces = 0;
          for (int d = 0; d < 3; ++d)
            n_on_faces += g[d] == 0 || g[d] == n[d] - 1;
          const int expected_neighbours[4] = {18, 13, 9, 6};
          EXPECT_EQ(lattice.n_neighbours(s), expected_neighbours[n_on_faces]) << "sphere " << s;
          ++count[static_cast<int>(lattice.sphere_class(s))];
        }
      EXPECT_EQ(count[0], a * b * c);
      EXPECT_EQ(count[1], 2 * (a * b + b * c + a * c));
      EXPECT_EQ(count[2], 4 * (a + b + c));
      EXPECT_EQ(count[3], 8);
      EXPECT_EQ(count[4], 0);
      const long nx = n[0], ny = n[1], nz = n[2];
      const long edges = (nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1);
      const long diagonals = 2 * ((nx - 1) * (ny - 1) * nz + (nx - 1) * ny * (nz - 1) + nx * (ny - 1) * (nz - 1));
      EXPECT_EQ(static_cast<long>(lattice.n_bonds()), edges + diagonals);
      EXPECT_EQ(static_cast<long>(lattice.n_cells()), (nx - 1) * (ny - 1) * (nz - 1));
    }
}

TEST(CubicLattice, BondsOfCellsAndRemoval)
{
  CubicLattice lattice = make(4, 4, 4);
  const std::size_t s = lattice.index(1, 1, 1);
  // Interior edge bonds lie in 4 cells, diagonals in 2; on the faces fewer.
  for (int d = 0; d < CubicLattice::n_directions; ++d)
    EXPECT_EQ(lattice.n_cells_of_bond(s, d), CubicLattice::n_cells_of_bond_unbounded(d)) << d;
  EXPECT_EQ(lattice.n_cells_of_bond(lattice.index(1, 0, 1), 0), 2); // x-edge in the face y = 0
  EXPECT_EQ(lattice.n_cells_of_bond(lattice.index(1, 0, 0), 3), 1); // diagonal in the face z = 0: one cell
  EXPECT_EQ(lattice.n_cells_of_bond(lattice.index(0, 0, 0), 0), 1); // along the edge y = z = 0
  // Removing a bond removes the cells that contain it and changes neighbour counts.
  const std::size_t cells_before = lattice.n_cells();
  lattice.remove_bond(s, 0);
  EXPECT_EQ(lattice.n_cells(), cells_before - 4);
  EXPECT_EQ(lattice.n_neighbours(s), 17);
  EXPECT_EQ(lattice.sphere_class(s), SphereClass::other);
}

TEST(CubicLattice, PredicateLeavesOutBondsAcrossAPlane)
{
  CubicLattice lattice({{6, 3, 3}}, 1.0, {{0, 0, 0}}, dsem::GeometryConvention::centres);
  // A cut between x = 2 and x = 3: no bond may join the two sides.
  lattice.create_bonds([&](std::size_t a, std::size_t b) {
    return (lattice.reference_position(a)[0] < 2.5) == (lattice.reference_position(b)[0] < 2.5);
  });
  for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
    for (int d = 0; d < CubicLattice::n_directions; ++d)
      if (lattice.has_bond(s, d))
        {
          const std::size_t j = s + lattice.offset(d);
          EXPECT_EQ(lattice.reference_position(s)[0] < 2.5, lattice.reference_position(j)[0] < 2.5);
        }
  // Spheres on the cut faces became surface-like (13 neighbours in the face interior).
  EXPECT_EQ(lattice.n_neighbours(lattice.index(2, 1, 1)), 13);
  EXPECT_EQ(lattice.n_neighbours(lattice.index(3, 1, 1)), 13);
}

TEST(CubicLattice, EmptySitesHaveNoBondsCellsOrVolumeAndTheirNeighboursAreSurfaceSpheres)
{
  // A square tube along x: 6 x 7 x 7 sites, the bore j, k in 2 ... 4 empty, walls 2 sites thick.
  CubicLattice lattice({{6, 7, 7}}, 1.0, {{0, 0, 0}}, dsem::GeometryConvention::centres);
  std::vector<std::uint8_t> empty(lattice.n_spheres(), 0);
  auto in_bore = [](int j, int k) { return j >= 2 && j <= 4 && k >= 2 && k <= 4; };
  for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
    {
      const auto g = lattice.grid_index(s);
      empty[s] = in_bore(g[1], g[2]);
    }
  lattice.set_empty_sites(empty);
  lattice.create_bonds();
  EXPECT_EQ(lattice.n_empty_sites(), 6u * 9u);
  std::size_t bonds_at_empty = 0;
  for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
    {
      EXPECT_EQ(lattice.is_empty_site(s), empty[s] != 0);
      if (empty[s])
        {
          EXPECT_EQ(lattice.n_neighbours(s), 0);
          EXPECT_FALSE(lattice.has_cell(s));
          EXPECT_EQ(lattice.n_geometric_cells_around(s), 0);
        }
      for (int d = 0; d < CubicLattice::n_directions; ++d)
        if (lattice.has_bond(s, d) && (empty[s] || empty[s + lattice.offset(d)]))
          ++bonds_at_empty;
    }
  EXPECT_EQ(bonds_at_empty, 0u);
  // The bore's wall: a sphere of the inner face away from the tube's ends and the bore's edges has
  // the 13 bonds of a surface sphere; along a bore edge 14, and across from it 17 (both other);
  // the outer walls as on a box.
  const std::size_t wall = lattice.index(2, 1, 3);
  EXPECT_EQ(lattice.sphere_class(wall), SphereClass::surface);
  EXPECT_EQ(lattice.n_neighbours(lattice.index(2, 1, 2)), 14);
  EXPECT_EQ(lattice.n_neighbours(lattice.index(2, 1, 1)), 17);
  EXPECT_EQ(lattice.sphere_class(lattice.index(2, 0, 3)), SphereClass::surface);
  EXPECT_EQ(lattice.n_geometric_cells_around(wall), 4);
  // Cells: the box's 5 x 6 x 6, less the 5 x 4 x 4 that touch an empty site.
  EXPECT_EQ(lattice.n_cells(), 5u * 36u - 5u * 16u);
  // No empty sites: the flags are dropped.
  lattice.set_empty_sites(std::vector<std::uint8_t>(lattice.n_spheres(), 0));
  EXPECT_FALSE(lattice.has_empty_sites());
  EXPECT_FALSE(lattice.is_empty_site(wall));
}
