// Continuum-consistent J2 plasticity of a lattice (DESIGN 4.5): each sphere carries a plastic
// strain. Its total strain is the Green-Lagrange strain of the least-squares deformation gradient
// of its bonded neighbourhood, G_i = (sum_b (u_j - u_i) (x) X_ij) (sum_b X_ij (x) X_ij)^-1; the
// trial stress C : (E_i - e_p) is returned to the von Mises surface, and the bonds then see only
// elastic deformation: delta_e = delta - (X . e_p_bar . X) / l with e_p_bar the mean of the two
// spheres' plastic strains (cells subtract the mean of their 8 corners). Under homogeneous
// deformation this is exactly the continuum J2 model.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/lattice/CubicLattice.h"
#include "dsem/model/Material.h"
#include "dsem/plasticity/J2ReturnMapping.h"
#include "dsem/system/LatticeState.h"

#include <array>
#include <cstdint>
#include <vector>

namespace dsem
{
  class SpherePlasticity
  {
  public:
    SpherePlasticity(const CubicLattice &lattice, const Material &material);

    // Recomputes the neighbourhood matrices after bonds were removed.
    void rebuild();

    // Green-Lagrange strain of every sphere (6 per sphere).
    void strains(const VectorField &u, std::vector<double> &strain) const;

    // Return mapping of every sphere from the committed state; writes plastic strains of the
    // trial state and returns the plastic work of the increment, sum_i V_i sigma_i : d e_p.
    double return_map(const VectorField &u, const LatticeState &committed, LatticeState &trial,
                      const std::vector<double> &volume) const;

    const J2ReturnMapping &law() const { return law_; }
    void initialize(LatticeState &state) const;

  private:
    const CubicLattice &lattice_;
    J2ReturnMapping law_;
    std::vector<std::uint16_t> pattern_;               // per sphere: index into inverse_
    std::vector<std::array<double, 9>> inverse_;       // (sum X (x) X)^-1 per bond pattern
  };
} // namespace dsem
