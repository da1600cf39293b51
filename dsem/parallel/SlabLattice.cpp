#include "dsem/parallel/SlabLattice.h"

#include <stdexcept>

namespace dsem
{
  SlabLattice::SlabLattice(int axis, const CubicLattice::Index3 &n_global, int first_plane, int end_plane,
                           double spacing, const CubicLattice::Point &first_centre, GeometryConvention convention,
                           const SpringConstants &interior, StiffnessModel model, BoundaryRule rule, const Keep &keep,
                           const Refine &refine, const BondFilter &bonds)
    : axis_(axis), first_plane_(first_plane), end_plane_(end_plane)
  {
    if (first_plane < 0 || end_plane > n_global[axis] || end_plane - first_plane < 2)
      throw std::invalid_argument("SlabLattice: planes [" + std::to_string(first_plane) + ", " +
                                  std::to_string(end_plane) + ") of " + std::to_string(n_global[axis]));
    CubicLattice::Index3 n = n_global;
    n[axis] = end_plane - first_plane;
    CubicLattice::Point origin = first_centre;
    origin[axis] += first_plane * spacing;
    lattice_ = std::make_unique<CubicLattice>(n, spacing, origin, convention);
    if (bonds)
      lattice_->create_bonds([&](std::size_t a, std::size_t b) { return bonds(global_grid(a), global_grid(b)); });
    else
      lattice_->create_bonds();
    stiffness_ = std::make_unique<LatticeStiffness>(*lattice_, interior, model, rule);
    if (refine)
      {
        CubicLattice::Index3 offset{{0, 0, 0}};
        offset[axis] = first_plane;
        refine(*stiffness_, offset);
      }
    if (keep)
      {
        auto bond_kept = [&](std::size_t s, int d) {
          const int p = plane_of(s), q = p + CubicLattice::directions()[d][axis_];
          return keep(std::min(p, q), std::max(p, q), p);
        };
        // A dropped bond loses its normal spring. Its tangential spring stays in the objective
        // model, where it lives in the cells (a kept cell needs all its bonds' shares); classic
        // bonds carry it themselves and lose it too.
        const bool classic = model == StiffnessModel::classic;
        stiffness_->scale_bonds([&](std::size_t s, int d) { return bond_kept(s, d) ? 1.0 : 0.0; },
                                [&](std::size_t s, int d) { return bond_kept(s, d) || !classic ? 1.0 : 0.0; });
        stiffness_->scale_cells([&](std::size_t c) {
          const int p = plane_of(c);
          return keep(p, p + 1, p) ? 1.0 : 0.0;
        });
      }
    force_ = std::make_unique<InternalForce>(*stiffness_);
  }
} // namespace dsem
