#include "dsem/bonds/LatticeStiffness.h"

#include <algorithm>

#include <map>
#include <stdexcept>

namespace dsem
{
  namespace
  {
    constexpr int nd = CubicLattice::n_directions;

    // Assigns codes 1, 2, ... to distinct keys; code 0 is reserved for "absent".
    template <class Key>
    class CodeBook
    {
    public:
      std::uint8_t code(const Key &key)
      {
        auto it = codes_.find(key);
        if (it != codes_.end())
          return it->second;
        if (keys_.size() >= 255)
          throw std::runtime_error("more than 255 distinct bond or cell stiffnesses");
        keys_.push_back(key);
        const auto c = static_cast<std::uint8_t>(keys_.size());
        codes_.emplace(key, c);
        return c;
      }
      const std::vector<Key> &keys() const { return keys_; }

    private:
      std::map<Key, std::uint8_t> codes_;
      std::vector<Key> keys_;
    };
  } // namespace

  LatticeStiffness::LatticeStiffness(const CubicLattice &lattice, const SpringConstants &interior,
                                     StiffnessModel model, BoundaryRule rule)
    : lattice_(lattice), interior_(interior), model_(model), rule_(rule)
  {
    rebuild();
  }

  double LatticeStiffness::rule_factor(std::size_t s, int d) const
  {
    // The seed rule starts from interior stiffness everywhere; the calibrated one from the cell
    // rule. Their refinements come through scale_bonds / scale_cells.
    if (rule_ == BoundaryRule::uniform || rule_ == BoundaryRule::seed)
      return 1.0;
    return static_cast<double>(lattice_.n_cells_of_bond(s, d)) / CubicLattice::n_cells_of_bond_unbounded(d);
  }

  void LatticeStiffness::scale_bonds(const std::function<double(std::size_t, int)> &normal_factor,
                                     const std::function<double(std::size_t, int)> &tangential_factor)
  {
    const std::size_t n = nd * lattice_.n_spheres();
    if (normal_scale_.empty())
      normal_scale_.assign(n, 1.0), tangential_scale_.assign(n, 1.0);
    for (std::size_t s = 0; s < lattice_.n_spheres(); ++s)
      for (int d = 0; d < nd; ++d)
        if (lattice_.has_bond(s, d))
          {
            if (normal_factor)
              normal_scale_[nd * s + d] *= normal_factor(s, d);
            if (tangential_factor)
              tangential_scale_[nd * s + d] *= tangential_factor(s, d);
          }
    rebuild();
  }

  void LatticeStiffness::scale_cells(const std::function<double(std::size_t)> &factor)
  {
    if (cell_scale_.empty())
      cell_scale_.assign(lattice_.n_spheres(), 1.0);
    for (std::size_t c = 0; c < lattice_.n_spheres(); ++c)
      if (lattice_.has_cell(c))
        cell_scale_[c] *= factor(c);
    rebuild();
  }

  void LatticeStiffness::rebuild()
  {
    const std::size_t n_spheres = lattice_.n_spheres();
    std::vector<double> kn(nd * n_spheres, 0.0), ks(nd * n_spheres, 0.0);
    for (std::size_t s = 0; s < n_spheres; ++s)
      for (int d = 0; d < nd; ++d)
        if (lattice_.has_bond(s, d))
          {
            const bool diagonal = CubicLattice::is_diagonal(d);
            const double f = rule_factor(s, d);
            const double sn = normal_scale_.empty() ? 1.0 : normal_scale_[nd * s + d];
            const double st = tangential_scale_.empty() ? 1.0 : tangential_scale_[nd * s + d];
            kn[nd * s + d] = f * sn * (diagonal ? interior_.kn_diagonal : interior_.kn_edge);
            ks[nd * s + d] = f * st * (diagonal ? interior_.ks_diagonal : interior_.ks_edge);
          }
    encode(kn, ks);
  }

  void LatticeStiffness::encode(const std::vector<double> &kn, const std::vector<double> &ks)
  {
    const std::size_t n_spheres = lattice_.n_spheres();
    const bool objective = model_ == StiffnessModel::objective;
    const double L = lattice_.spacing();

    // Bonds: objective keeps only the normal part per bond; its tangential part moves to the cells.
    CodeBook<std::pair<double, double>> bonds;
    bond_codes_.assign(nd * n_spheres, 0);
    for (std::size_t b = 0; b < kn.size(); ++b)
      {
        const std::size_t s = b / nd;
        const int d = static_cast<int>(b % nd);
        if (lattice_.has_bond(s, d))
          bond_codes_[d * n_spheres + s] = bonds.code({kn[b], objective ? 0.0 : ks[b]});
      }
    normal_table_.assign(1, 0.0);
    tangential_table_.assign(1, 0.0);
    for (const auto &key : bonds.keys())
      normal_table_.push_back(key.first), tangential_table_.push_back(key.second);
    has_bond_tangential_ = false;
    for (double v : tangential_table_)
      has_bond_tangential_ |= v != 0.0;

    // Cells: volumetric modulus K_v L^3 and, objective only, tangential coefficients. A bond's
    // tangential energy is shared equally by the cells that contain it.
    using CellKey = std::array<double, 1 + nd>;
    CodeBook<CellKey> cells;
    cell_codes_.assign(n_spheres, 0);
    const double volumetric = objective ? interior_.volumetric_modulus * L * L * L : 0.0;
    for (std::size_t c = 0; c < n_spheres; ++c)
      {
        if (!lattice_.has_cell(c))
          continue;
        CellKey key{};
        key[0] = volumetric;
        if (objective)
          {
            const CubicLattice::Index3 g = lattice_.grid_index(c);
            const int i = g[0], j = g[1], k = g[2];
            // The bonds of the cell by direction, as (sphere, direction) pairs.
            auto add = [&](int a, int bb, int cc, int d) {
              const std::size_t s = lattice_.index(a, bb, cc);
              const int n_cells = lattice_.n_cells_of_bond(s, d);
              const double length2 = CubicLattice::is_diagonal(d) ? 2 * L * L : L * L;
              key[1 + d] += ks[nd * s + d] * length2 / n_cells;
            };
            for (int u = 0; u < 2; ++u)
              for (int v = 0; v < 2; ++v)
                add(i, j + u, k + v, 0), add(i + u, j, k + v, 1), add(i + u, j + v, k, 2);
            for (int u = 0; u < 2; ++u)
              add(i, j, k + u, 3), add(i, j + 1, k + u, 4), add(i, j + u, k, 5), add(i, j + u, k + 1, 6),
                add(i + u, j, k, 7), add(i + u, j, k + 1, 8);
          }
        if (!cell_scale_.empty())
          for (double &v : key)
            v *= cell_scale_[c];
        bool any = false;
        for (double v : key)
          any |= v != 0.0;
        if (any)
          cell_codes_[c] = cells.code(key);
      }
    volumetric_table_.assign(1, 0.0);
    cell_tangential_table_.assign(1, CellTangential{});
    has_cell_volumetric_ = has_cell_tangential_ = false;
    for (const CellKey &key : cells.keys())
      {
        volumetric_table_.push_back(key[0]);
        CellTangential t;
        for (int d = 0; d < nd; ++d)
          t[d] = key[1 + d];
        cell_tangential_table_.push_back(t);
        has_cell_volumetric_ |= key[0] != 0.0;
        for (double v : t)
          has_cell_tangential_ |= v != 0.0;
      }
    summarise_rows();
  }

  void LatticeStiffness::summarise_rows()
  {
    const int nx = lattice_.n()[0];
    const std::size_t n_rows = static_cast<std::size_t>(lattice_.n()[1]) * lattice_.n()[2];
    const std::size_t n_spheres = lattice_.n_spheres();
    // The code shared by c[1] ... c[count - 2], or 0.
    auto interior = [](const std::uint8_t *c, int count) -> std::uint8_t {
      if (count < 3)
        return 0;
      for (int i = 2; i < count - 1; ++i)
        if (c[i] != c[1])
          return 0;
      return c[1];
    };
    row_interior_bond_codes_.assign(nd * n_rows, 0);
    row_interior_cell_codes_.assign(n_rows, 0);
    row_has_terms_.assign(n_rows, 0);
    row_is_bonded_.assign(n_rows, 0);
    const int ny = lattice_.n()[1];
    auto any = [](const std::uint8_t *c, int count) { return std::any_of(c, c + count, [](std::uint8_t v) { return v != 0; }); };
    for (std::size_t row = 0; row < n_rows; ++row)
      {
        bool terms = any(cell_codes_.data() + row * nx, nx - 1);
        for (int d = 0; d < nd; ++d)
          {
            const auto &e = CubicLattice::directions()[d];
            const std::uint8_t *c = bond_codes_.data() + d * n_spheres + row * nx;
            const int count = nx - e[0];
            row_interior_bond_codes_[d * n_rows + row] = interior(c, count);
            if (any(c, count))
              {
                // A bond code exists only where the far sphere does: its row is inside.
                const std::size_t j = row % ny, kz = row / ny;
                row_is_bonded_[row] = 1;
                row_is_bonded_[(j + e[1]) + ny * (kz + e[2])] = 1;
                terms = true;
              }
          }
        row_interior_cell_codes_[row] = interior(cell_codes_.data() + row * nx, nx - 1);
        row_has_terms_[row] = terms ? 1 : 0;
      }
  }
} // namespace dsem
