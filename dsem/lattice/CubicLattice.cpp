#include "dsem/lattice/CubicLattice.h"

#include <stdexcept>

namespace dsem
{
  const std::array<CubicLattice::Index3, CubicLattice::n_directions> &CubicLattice::directions()
  {
    static const std::array<Index3, n_directions> d{{{{1, 0, 0}},
                                                     {{0, 1, 0}},
                                                     {{0, 0, 1}},
                                                     {{1, 1, 0}},
                                                     {{1, -1, 0}},
                                                     {{1, 0, 1}},
                                                     {{1, 0, -1}},
                                                     {{0, 1, 1}},
                                                     {{0, 1, -1}}}};
    return d;
  }

  CubicLattice::CubicLattice(Index3 n, double spacing, Point first_centre, GeometryConvention convention)
    : n_(n), n_spheres_(static_cast<std::size_t>(n[0]) * n[1] * n[2]), spacing_(spacing)
    , first_centre_(first_centre), convention_(convention)
  {
    if (n[0] < 2 || n[1] < 2 || n[2] < 2)
      throw std::invalid_argument("CubicLattice needs at least 2 spheres in every direction");
    if (!(spacing > 0))
      throw std::invalid_argument("CubicLattice needs a positive spacing");
    for (int d = 0; d < n_directions; ++d)
      {
        const Index3 &e = directions()[d];
        offsets_[d] = e[0] + static_cast<std::ptrdiff_t>(n_[0]) * (e[1] + static_cast<std::ptrdiff_t>(n_[1]) * e[2]);
      }
    bond_state_.assign(n_directions * n_spheres_, 0);
    cell_state_.assign(n_spheres_, 0);
  }

  CubicLattice::Point CubicLattice::reference_position(std::size_t s) const
  {
    const Index3 g = grid_index(s);
    return {{first_centre_[0] + g[0] * spacing_, first_centre_[1] + g[1] * spacing_,
             first_centre_[2] + g[2] * spacing_}};
  }

  void CubicLattice::set_empty_sites(const std::vector<std::uint8_t> &empty_site)
  {
    if (empty_site.size() != n_spheres_)
      throw std::invalid_argument("CubicLattice::set_empty_sites: one flag per site");
    n_empty_sites_ = 0;
    for (std::uint8_t e : empty_site)
      n_empty_sites_ += e != 0;
    if (n_empty_sites_ > 0)
      empty_site_ = empty_site;
    else
      empty_site_.clear();
  }

  void CubicLattice::create_bonds(const BondPredicate &keep)
  {
    ++bond_revision_;
    n_bonds_ = 0;
    for (std::size_t s = 0; s < n_spheres_; ++s)
      {
        const Index3 g = grid_index(s);
        for (int d = 0; d < n_directions; ++d)
          {
            const Index3 &e = directions()[d];
            const std::size_t t = static_cast<std::size_t>(s + offsets_[d]);
            const bool present = inside(g[0] + e[0], g[1] + e[1], g[2] + e[2]) && !is_empty_site(s) &&
                                 !is_empty_site(t) && (!keep || keep(s, t));
            bond_state_[n_directions * s + d] = present ? 1 : 0;
            n_bonds_ += present;
          }
      }
    n_cells_ = 0;
    for (std::size_t s = 0; s < n_spheres_; ++s)
      {
        bool whole = geometric_cell(s);
        if (whole)
          {
            const Index3 g = grid_index(s);
            const int i = g[0], j = g[1], k = g[2];
            auto bond = [&](int a, int b, int c, int d) { return has_bond(index(a, b, c), d); };
            for (int u = 0; u < 2 && whole; ++u)
              for (int v = 0; v < 2 && whole; ++v)
                whole = bond(i, j + u, k + v, 0) && bond(i + u, j, k + v, 1) && bond(i + u, j + v, k, 2);
            for (int u = 0; u < 2 && whole; ++u)
              whole = bond(i, j, k + u, 3) && bond(i, j + 1, k + u, 4) && bond(i, j + u, k, 5) &&
                      bond(i, j + u, k + 1, 6) && bond(i + u, j, k, 7) && bond(i + u, j, k + 1, 8);
          }
        cell_state_[s] = whole ? 1 : 0;
        n_cells_ += whole;
      }
  }

  void CubicLattice::remove_bond(std::size_t s, int d)
  {
    std::uint8_t &state = bond_state_[n_directions * s + d];
    if (state == 0)
      return;
    state = 0;
    --n_bonds_;
    ++bond_revision_;
    std::array<std::size_t, 4> cells;
    const int n = cells_of_bond(s, d, cells);
    for (int c = 0; c < n; ++c)
      if (cell_state_[cells[c]])
        {
          cell_state_[cells[c]] = 0;
          --n_cells_;
        }
  }

  bool CubicLattice::geometric_cell(std::size_t s) const
  {
    const Index3 g = grid_index(s);
    if (!(g[0] + 1 < n_[0] && g[1] + 1 < n_[1] && g[2] + 1 < n_[2]))
      return false;
    if (n_empty_sites_ > 0)
      for (std::size_t q : cell_spheres(s))
        if (empty_site_[q])
          return false;
    return true;
  }

  int CubicLattice::n_neighbours(std::size_t s) const
  {
    const Index3 g = grid_index(s);
    int count = 0;
    for (int d = 0; d < n_directions; ++d)
      {
        count += has_bond(s, d);
        const Index3 &e = directions()[d];
        if (inside(g[0] - e[0], g[1] - e[1], g[2] - e[2]))
          count += has_bond(static_cast<std::size_t>(s - offsets_[d]), d);
      }
    return count;
  }

  int CubicLattice::cells_of_bond(std::size_t s, int d, std::array<std::size_t, 4> &cells) const
  {
    const Index3 g = grid_index(s);
    const int i = g[0], j = g[1], k = g[2];
    // Lower corners of the cells containing the bond, by direction (see the header's layout).
    std::array<Index3, 4> corner;
    int n = 0;
    switch (d)
      {
      case 0:
        for (int b = 0; b < 2; ++b)
          for (int c = 0; c < 2; ++c)
            corner[n++] = {{i, j - b, k - c}};
        break;
      case 1:
        for (int a = 0; a < 2; ++a)
          for (int c = 0; c < 2; ++c)
            corner[n++] = {{i - a, j, k - c}};
        break;
      case 2:
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b)
            corner[n++] = {{i - a, j - b, k}};
        break;
      case 3: corner[n++] = {{i, j, k}}, corner[n++] = {{i, j, k - 1}}; break;
      case 4: corner[n++] = {{i, j - 1, k}}, corner[n++] = {{i, j - 1, k - 1}}; break;
      case 5: corner[n++] = {{i, j, k}}, corner[n++] = {{i, j - 1, k}}; break;
      case 6: corner[n++] = {{i, j, k - 1}}, corner[n++] = {{i, j - 1, k - 1}}; break;
      case 7: corner[n++] = {{i, j, k}}, corner[n++] = {{i - 1, j, k}}; break;
      case 8: corner[n++] = {{i, j, k - 1}}, corner[n++] = {{i - 1, j, k - 1}}; break;
      default: throw std::invalid_argument("bond direction out of range");
      }
    int kept = 0;
    for (int c = 0; c < n; ++c)
      {
        const Index3 &q = corner[c];
        if (q[0] >= 0 && q[1] >= 0 && q[2] >= 0 && q[0] + 1 < n_[0] && q[1] + 1 < n_[1] && q[2] + 1 < n_[2])
          cells[kept++] = index(q[0], q[1], q[2]);
      }
    return kept;
  }

  int CubicLattice::n_cells_of_bond(std::size_t s, int d) const
  {
    std::array<std::size_t, 4> cells;
    const int n = cells_of_bond(s, d, cells);
    int count = 0;
    for (int c = 0; c < n; ++c)
      count += has_cell(cells[c]);
    return count;
  }

  int CubicLattice::n_geometric_cells_around(std::size_t s) const
  {
    const Index3 g = grid_index(s);
    int count = 0;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int c = 0; c < 2; ++c)
          {
            const int i = g[0] - a, j = g[1] - b, k = g[2] - c;
            count += inside(i, j, k) && geometric_cell(index(i, j, k));
          }
    return count;
  }

  std::array<std::size_t, 8> CubicLattice::cell_spheres(std::size_t s) const
  {
    std::array<std::size_t, 8> spheres;
    for (int a = 0; a < 8; ++a)
      spheres[a] = s + (a & 1) + n_[0] * (((a >> 1) & 1) + n_[1] * ((a >> 2) & 1));
    return spheres;
  }
} // namespace dsem
