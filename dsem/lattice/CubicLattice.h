// Spheres of radius r on a simple cubic lattice (spacing L = 2r) filling a box, with the bonds
// of the edge family (distance L, 6 per sphere) and the face-diagonal family (sqrt(2) L, 12 per
// sphere), and the basic cubes ("cells") of 8 spheres.
//
// Everything regular is implicit: sphere s sits at grid index (i, j, k), s = i + nx (j + ny k);
// bond (s, d) joins s to s + offset(d) for one of the 9 forward directions d; cell s has sphere s
// as its lower corner. Per bond and per cell one byte records presence (0 = absent), so bonds can
// be left out through a predicate (cracks) or broken later without changing the layout. Sites
// may hold no sphere (voids of the body, a tube's bore): such a site keeps its index, so the
// layout stays implicit, but it has no bonds, no cells and no volume.
#pragma once

#include "dsem/lattice/GeometryConvention.h"
#include "dsem/lattice/SphereClass.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace dsem
{
  class CubicLattice
  {
  public:
    static constexpr int n_directions = 9; // forward bond directions per sphere
    static constexpr int n_edge_directions = 3;
    using Index3 = std::array<int, 3>;
    using Point = std::array<double, 3>;
    // keep(a, b): may spheres a and b be bonded? (e.g. false when the bond crosses a crack)
    using BondPredicate = std::function<bool(std::size_t a, std::size_t b)>;

    // n: spheres per direction (each >= 2); spacing L; first_centre: centre of sphere (0,0,0).
    CubicLattice(Index3 n, double spacing, Point first_centre, GeometryConvention convention);

    // Marks the sites that hold no sphere (empty_site[s] != 0), before create_bonds.
    void set_empty_sites(const std::vector<std::uint8_t> &empty_site);
    bool has_empty_sites() const { return n_empty_sites_ > 0; }
    std::size_t n_empty_sites() const { return n_empty_sites_; }
    std::size_t n_occupied_sites() const { return n_spheres_ - n_empty_sites_; } // the real spheres
    bool is_empty_site(std::size_t s) const { return n_empty_sites_ > 0 && empty_site_[s] != 0; }

    // Creates every bond between two spheres that the predicate keeps (all by default) and then
    // the cells whose 12 edges and 12 face diagonals all exist.
    void create_bonds(const BondPredicate &keep = {});

    static const std::array<Index3, n_directions> &directions();
    static bool is_diagonal(int d) { return d >= n_edge_directions; }

    const Index3 &n() const { return n_; }
    std::size_t n_spheres() const { return n_spheres_; }
    double spacing() const { return spacing_; }
    double radius() const { return 0.5 * spacing_; }
    GeometryConvention convention() const { return convention_; }
    const Point &first_centre() const { return first_centre_; }

    std::size_t index(int i, int j, int k) const
    {
      return static_cast<std::size_t>(i) + n_[0] * (static_cast<std::size_t>(j) + n_[1] * static_cast<std::size_t>(k));
    }
    Index3 grid_index(std::size_t s) const
    {
      const int i = static_cast<int>(s % n_[0]);
      const std::size_t rest = s / n_[0];
      return {{i, static_cast<int>(rest % n_[1]), static_cast<int>(rest / n_[1])}};
    }
    bool inside(int i, int j, int k) const
    {
      return i >= 0 && j >= 0 && k >= 0 && i < n_[0] && j < n_[1] && k < n_[2];
    }
    Point reference_position(std::size_t s) const;
    // Index offset of direction d (neighbour = s + offset(d)).
    std::ptrdiff_t offset(int d) const { return offsets_[d]; }

    bool has_bond(std::size_t s, int d) const { return bond_state_[n_directions * s + d] != 0; }
    void remove_bond(std::size_t s, int d);
    const std::vector<std::uint8_t> &bond_state() const { return bond_state_; }
    bool has_cell(std::size_t s) const { return cell_state_[s] != 0; }
    const std::vector<std::uint8_t> &cell_state() const { return cell_state_; }
    // A cell whose 8 sites hold spheres (owns volume even when cut by a crack).
    bool geometric_cell(std::size_t s) const;

    std::size_t n_bonds() const { return n_bonds_; }
    // Counts create_bonds and remove_bond calls: whoever caches something that depends on the
    // bond set (the contact neighbour list) compares it.
    std::size_t bond_revision() const { return bond_revision_; }
    std::size_t n_cells() const { return n_cells_; }
    int n_neighbours(std::size_t s) const;
    SphereClass sphere_class(std::size_t s) const { return sphere_class_from_bond_count(n_neighbours(s)); }
    // How many cells contain bond (s, d): now, and in an unbounded intact lattice (4 or 2).
    int n_cells_of_bond(std::size_t s, int d) const;
    static int n_cells_of_bond_unbounded(int d) { return is_diagonal(d) ? 2 : 4; }
    // The lower-corner cells of the (up to 4) cells that contain bond (s, d).
    int cells_of_bond(std::size_t s, int d, std::array<std::size_t, 4> &cells) const;
    // Number of geometric cells around sphere s (0..8): its owned volume is that / 8 of L^3 in
    // the centres convention.
    int n_geometric_cells_around(std::size_t s) const;

    // The 8 spheres of cell s in the order of sign vectors: corner a has offsets (a&1, a>>1&1, a>>2&1).
    std::array<std::size_t, 8> cell_spheres(std::size_t s) const;

  private:
    Index3 n_;
    std::size_t n_spheres_;
    double spacing_;
    Point first_centre_;
    GeometryConvention convention_;
    std::array<std::ptrdiff_t, n_directions> offsets_;
    std::vector<std::uint8_t> bond_state_;
    std::vector<std::uint8_t> cell_state_;
    std::vector<std::uint8_t> empty_site_; // sized only when there are empty sites
    std::size_t n_empty_sites_ = 0;
    std::size_t n_bonds_ = 0;
    std::size_t n_cells_ = 0;
    std::size_t bond_revision_ = 0;
  };
} // namespace dsem
