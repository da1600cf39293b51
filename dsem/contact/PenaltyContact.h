// Contact between spheres that are not bonded (crack faces closing, folds touching): a linear
// repulsive penalty f = k (2r - d) n for centre distance d < 2r, found with a cell list of bin
// size 2r over the current positions, rebuilt at every evaluation. Bonded pairs (intact bonds)
// never interact through contact; broken or never-created bonds do.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/lattice/CubicLattice.h"

#include <Eigen/SparseCore>

#include <cstddef>
#include <vector>

namespace dsem
{
  class PenaltyContact
  {
  public:
    struct Statistics
    {
      std::size_t n_contacts = 0;
      double max_overlap = 0; // largest 2r - d over the contacts [m]
      double energy = 0;      // penalty energy sum k (2r - d)^2 / 2 [J]
    };

    PenaltyContact(const CubicLattice &lattice, double stiffness);

    // Adds contact forces to f; returns the statistics of this configuration.
    Statistics add_forces(const VectorField &u, VectorField &f) const;
    // Adds the contact tangent (k n n - k (2r - d)/d (I - n n) per pair) to triplets.
    void add_tangent(const VectorField &u, std::vector<Eigen::Triplet<double>> &triplets) const;

    double stiffness() const { return stiffness_; }

  private:
    template <class Visit>
    void for_each_pair(const VectorField &u, Visit &&visit) const;
    bool bonded(std::size_t a, std::size_t b) const;

    const CubicLattice &lattice_;
    double stiffness_;
    double contact_distance_; // 2 r
  };
} // namespace dsem
