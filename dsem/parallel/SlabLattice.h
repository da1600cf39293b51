// The lattice planes [first_plane, end_plane) along the decomposition axis of a whole box
// lattice, with the stiffness the whole lattice gives them, and only the bonds and cells a caller
// keeps (the others get zero stiffness, so the force kernel computes them as nothing).
//
// The stiffness is LatticeStiffness on the local box, unchanged (plus the refinements the caller
// applies as to the whole lattice): a bond's boundary-rule factor and
// a cell's tangential coefficients depend only on the cells within one plane of the bond or cell,
// so every term lying at least one plane inside the box (two planes for the cells' tangential
// coefficients beyond the term's upper plane) is classified as in the whole lattice, and the cut
// planes do not look like free surfaces. SlabDecomposition::margin keeps such a border around the
// owned planes; terms a caller keeps must lie inside it (checked by the tests).
#pragma once

#include "dsem/bonds/BoundaryRule.h"
#include "dsem/bonds/InternalForce.h"
#include "dsem/bonds/LatticeStiffness.h"
#include "dsem/calibration/SpringConstants.h"
#include "dsem/calibration/StiffnessModel.h"
#include "dsem/lattice/CubicLattice.h"

#include <functional>
#include <memory>

namespace dsem
{
  class SlabLattice
  {
  public:
    // A bond or cell by the planes it spans (lowest, highest) and the plane of the sphere that
    // stores it (CubicLattice: a bond at its first sphere, a cell at its lower corner).
    using Keep = std::function<bool(int lowest, int highest, int storage)>;
    // Refinements of the stiffness that the whole lattice gets too (DsemSystem::refine_stiffness),
    // given the grid index of the box's sphere (0, 0, 0) in the whole lattice; applied before
    // `keep`.
    using Refine = std::function<void(LatticeStiffness &stiffness, const CubicLattice::Index3 &offset)>;
    // May the spheres at these grid indices of the whole lattice be bonded? (cracks; all by default)
    using BondFilter = std::function<bool(const CubicLattice::Index3 &a, const CubicLattice::Index3 &b)>;

    // axis, n_global, spacing, first_centre: the whole lattice (first_centre: sphere (0, 0, 0)).
    SlabLattice(int axis, const CubicLattice::Index3 &n_global, int first_plane, int end_plane, double spacing,
                const CubicLattice::Point &first_centre, GeometryConvention convention,
                const SpringConstants &interior, StiffnessModel model, BoundaryRule rule, const Keep &keep = {},
                const Refine &refine = {}, const BondFilter &bonds = {});
    SlabLattice(const SlabLattice &) = delete; // the stiffness refers to the lattice
    SlabLattice &operator=(const SlabLattice &) = delete;

    const CubicLattice &lattice() const { return *lattice_; }
    const LatticeStiffness &stiffness() const { return *stiffness_; }
    const InternalForce &force() const { return *force_; }
    int first_plane() const { return first_plane_; }
    int end_plane() const { return end_plane_; }
    int axis() const { return axis_; }
    // Global plane and grid index of a local sphere.
    int plane_of(std::size_t s) const { return lattice_->grid_index(s)[axis_] + first_plane_; }
    CubicLattice::Index3 global_grid(std::size_t s) const
    {
      CubicLattice::Index3 g = lattice_->grid_index(s);
      g[axis_] += first_plane_;
      return g;
    }

  private:
    int axis_, first_plane_, end_plane_;
    std::unique_ptr<CubicLattice> lattice_;
    std::unique_ptr<LatticeStiffness> stiffness_;
    std::unique_ptr<InternalForce> force_;
  };
} // namespace dsem
