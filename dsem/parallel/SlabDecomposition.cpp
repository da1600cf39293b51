#include "dsem/parallel/SlabDecomposition.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace dsem
{
  SlabDecomposition::SlabDecomposition(const Index3 &n_global, unsigned int n_ranks, unsigned int rank)
    : n_global_(n_global), n_ranks_(n_ranks), rank_(rank), axis_(choose_axis(n_global))
  {
    if (n_ranks == 0 || rank >= n_ranks)
      throw std::invalid_argument("SlabDecomposition: rank " + std::to_string(rank) + " of " + std::to_string(n_ranks));
    if (static_cast<unsigned int>(n_planes()) < n_ranks)
      throw std::invalid_argument("SlabDecomposition: " + std::to_string(n_planes()) + " lattice planes for " +
                                  std::to_string(n_ranks) + " ranks");
  }

  int SlabDecomposition::choose_axis(const Index3 &n)
  {
    int axis = 2;
    for (int d : {1, 0})
      if (n[d] > n[axis])
        axis = d;
    return axis;
  }

  int SlabDecomposition::first_owned_plane(unsigned int r) const
  {
    return static_cast<int>(static_cast<long long>(n_planes()) * r / n_ranks_);
  }

  int SlabDecomposition::end_owned_plane(unsigned int r) const { return first_owned_plane(r + 1); }

  int SlabDecomposition::first_local_plane(unsigned int r) const
  {
    return r == 0 ? 0 : std::max(0, first_owned_plane(r) - margin);
  }

  int SlabDecomposition::end_local_plane(unsigned int r) const
  {
    return r + 1 == n_ranks_ ? n_planes() : std::min(n_planes(), end_owned_plane(r) + margin);
  }

  SlabDecomposition::Index3 SlabDecomposition::local_n() const
  {
    Index3 n = n_global_;
    n[axis_] = end_local_plane() - first_local_plane();
    return n;
  }

  std::vector<int> SlabDecomposition::ghost_planes() const
  {
    std::vector<int> planes;
    if (has_lower_neighbour())
      planes.push_back(first_owned_plane() - 1);
    if (has_upper_neighbour())
      planes.push_back(end_owned_plane());
    return planes;
  }

  std::size_t SlabDecomposition::n_local_spheres() const
  {
    const Index3 n = local_n();
    return static_cast<std::size_t>(n[0]) * n[1] * n[2];
  }

  std::size_t SlabDecomposition::n_owned_spheres(unsigned int r) const
  {
    Index3 n = n_global_;
    n[axis_] = end_owned_plane(r) - first_owned_plane(r);
    return static_cast<std::size_t>(n[0]) * n[1] * n[2];
  }

  SlabDecomposition::Index3 SlabDecomposition::global_grid(std::size_t local) const
  {
    const Index3 n = local_n();
    Index3 g{{static_cast<int>(local % n[0]), static_cast<int>((local / n[0]) % n[1]),
              static_cast<int>(local / (static_cast<std::size_t>(n[0]) * n[1]))}};
    g[axis_] += first_local_plane();
    return g;
  }

  std::size_t SlabDecomposition::global_index(std::size_t local) const
  {
    const Index3 g = global_grid(local);
    return static_cast<std::size_t>(g[0]) +
           n_global_[0] * (static_cast<std::size_t>(g[1]) + n_global_[1] * static_cast<std::size_t>(g[2]));
  }

  std::size_t SlabDecomposition::local_index(const Index3 &global_grid) const
  {
    Index3 g = global_grid;
    g[axis_] -= first_local_plane();
    const Index3 n = local_n();
    if (g[axis_] < 0 || g[axis_] >= n[axis_])
      throw std::out_of_range("SlabDecomposition: plane " + std::to_string(global_grid[axis_]) + " is not local");
    return static_cast<std::size_t>(g[0]) + n[0] * (static_cast<std::size_t>(g[1]) + n[1] * static_cast<std::size_t>(g[2]));
  }

  std::vector<std::size_t> SlabDecomposition::plane_spheres(int plane) const
  {
    const Index3 n = local_n();
    const int p = plane - first_local_plane();
    if (p < 0 || p >= n[axis_])
      throw std::out_of_range("SlabDecomposition: plane " + std::to_string(plane) + " is not local");
    std::vector<std::size_t> spheres;
    Index3 lo{{0, 0, 0}}, hi = n;
    lo[axis_] = p, hi[axis_] = p + 1;
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j)
        for (int i = lo[0]; i < hi[0]; ++i)
          spheres.push_back(static_cast<std::size_t>(i) +
                            n[0] * (static_cast<std::size_t>(j) + n[1] * static_cast<std::size_t>(k)));
    return spheres;
  }

  std::vector<std::size_t> SlabDecomposition::owned_global_indices(unsigned int r) const
  {
    std::vector<std::size_t> indices;
    indices.reserve(n_owned_spheres(r));
    Index3 lo{{0, 0, 0}}, hi = n_global_;
    lo[axis_] = first_owned_plane(r), hi[axis_] = end_owned_plane(r);
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j)
        for (int i = lo[0]; i < hi[0]; ++i)
          indices.push_back(static_cast<std::size_t>(i) +
                            n_global_[0] * (static_cast<std::size_t>(j) + n_global_[1] * static_cast<std::size_t>(k)));
    return indices;
  }
} // namespace dsem
