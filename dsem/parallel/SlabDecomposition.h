// Splits a box lattice among MPI ranks into slabs of whole lattice planes normal to one axis
// (the longest one, so that slabs are thick and the planes exchanged are small). Rank r owns the
// planes [first_owned_plane(r), end_owned_plane(r)) and keeps a local box of them plus up to
// `margin` planes on each inner side:
//   * the first margin plane on each side is the ghost plane whose displacements the neighbour
//     sends every step (forward bonds and cells reach one plane, so the forces of every bond and
//     cell touching an owned sphere need only these);
//   * the second one is never exchanged; it is there so that the stiffness of every bond and cell
//     touching an owned sphere is classified exactly as in the whole lattice (a cell's tangential
//     coefficients depend on whether the cells beyond the ghost plane exist).
// Local sphere indices follow the layout of CubicLattice over the local box. Pure arithmetic:
// nothing here talks to MPI, so it is testable on one rank.
#pragma once

#include "dsem/lattice/CubicLattice.h"

#include <cstddef>
#include <vector>

namespace dsem
{
  class SlabDecomposition
  {
  public:
    using Index3 = CubicLattice::Index3;
    static constexpr int margin = 2;

    // Throws std::invalid_argument when there are fewer planes along the axis than ranks.
    SlabDecomposition(const Index3 &n_global, unsigned int n_ranks, unsigned int rank);

    // The longest direction; among equal ones z, then y, then x (z planes are contiguous in memory).
    static int choose_axis(const Index3 &n_global);

    const Index3 &n_global() const { return n_global_; }
    int axis() const { return axis_; }
    unsigned int n_ranks() const { return n_ranks_; }
    unsigned int rank() const { return rank_; }
    int n_planes() const { return n_global_[axis_]; }

    // Owned planes of any rank: as even as possible, in rank order.
    int first_owned_plane(unsigned int r) const;
    int end_owned_plane(unsigned int r) const;
    int first_owned_plane() const { return first_owned_plane(rank_); }
    int end_owned_plane() const { return end_owned_plane(rank_); }
    // Local box of a rank: owned planes plus the margin, clipped to the lattice.
    int first_local_plane(unsigned int r) const;
    int end_local_plane(unsigned int r) const;
    int first_local_plane() const { return first_local_plane(rank_); }
    int end_local_plane() const { return end_local_plane(rank_); }
    Index3 local_n() const;

    bool has_lower_neighbour() const { return rank_ > 0; }
    bool has_upper_neighbour() const { return rank_ + 1 < n_ranks_; }
    // Planes received from the neighbours every step (empty on the sides without one).
    std::vector<int> ghost_planes() const;

    bool owns_plane(int plane) const { return plane >= first_owned_plane() && plane < end_owned_plane(); }
    std::size_t n_local_spheres() const;
    std::size_t n_owned_spheres() const { return n_owned_spheres(rank_); }
    std::size_t n_owned_spheres(unsigned int r) const;

    // Local index <-> global grid index and global sphere index (CubicLattice layouts).
    Index3 global_grid(std::size_t local) const;
    std::size_t global_index(std::size_t local) const;
    std::size_t local_index(const Index3 &global_grid) const;
    int plane_of(std::size_t local) const { return global_grid(local)[axis_]; }
    bool is_owned(std::size_t local) const { return owns_plane(plane_of(local)); }

    // Local indices of the spheres of one (global) plane of the local box, in layout order.
    std::vector<std::size_t> plane_spheres(int plane) const;
    // Global indices of the spheres rank r owns, in the order of its local layout (the order in
    // which it sends owned values to rank 0).
    std::vector<std::size_t> owned_global_indices(unsigned int r) const;

  private:
    Index3 n_global_;
    unsigned int n_ranks_, rank_;
    int axis_;
  };
} // namespace dsem
