// Internal forces and strain energy of a lattice: f = -dW/du, the force the bonds and cells
// exert on the spheres. One loop per combination of stiffness terms, chosen at compile time, so a
// model without, say, cell terms runs a loop with no cell code in it.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/bonds/LatticeStiffness.h"

#include <array>
#include <vector>

namespace dsem
{
  class InternalForce
  {
  public:
    explicit InternalForce(const LatticeStiffness &stiffness);

    // Overwrites f; returns the strain energy W(u).
    double compute(const VectorField &u, VectorField &f) const;

    // Force on sphere s from bond (s, d) (zero if absent): for section resultants.
    std::array<double, 3> bond_force(const VectorField &u, std::size_t s, int d) const;

    // Love-Weber stress per sphere, sigma_s = (1/V_s) [sum_b f_b (x) (x_j - x_i) / 2 + cell
    // virials / 8], 9 entries per sphere (row-major). volume: owned volume per sphere.
    void sphere_stress(const VectorField &u, const std::vector<double> &volume, std::vector<double> &stress) const;

    const LatticeStiffness &stiffness() const { return stiffness_; }

  private:
    const LatticeStiffness &stiffness_;
  };
} // namespace dsem
