// The assembled tangent stiffness K = d^2 W / du^2 of a lattice at displacement u, as an Eigen
// sparse matrix over the 3 n displacement components (dof 3 s + c). Used by the static Newton
// solver, by eigenvalue stability checks and by tests of the force kernel.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/bonds/LatticeStiffness.h"

#include <Eigen/SparseCore>

#include <cstdint>
#include <vector>

namespace dsem
{
  class TangentStiffness
  {
  public:
    // Spring plasticity: per-bond plastic elongation, and which bonds are yielding (their normal
    // force is the constant yield force, so only its geometric part remains in the tangent).
    struct SpringState
    {
      const std::vector<double> *plastic_elongation = nullptr;
      const std::vector<std::uint8_t> *yielding = nullptr;
    };

    static Eigen::SparseMatrix<double> assemble(const LatticeStiffness &stiffness, const VectorField &u,
                                                const SpringState *springs = nullptr);

    // d f_i / d u_j = -K_b for bond (s, d) with relative displacement du = u_j - u_i: the block
    // K_b enters K as [K_b, -K_b; -K_b, K_b]. plastic: plastic elongation of the bond; yielding:
    // the normal spring is at its yield force.
    static void bond_block(const LatticeStiffness &stiffness, std::size_t s, int d, const double du[3], double K[3][3],
                           double plastic = 0.0, bool yielding = false);
    // 24 x 24 tangent of the cell terms of cell c (objective model) at corner displacements uc.
    static void cell_matrix(const LatticeStiffness &stiffness, std::size_t c, const double uc[8][3], double Kc[24][24]);
    // Per dof (3 s + c), sum over j of |K_ij| at the reference configuration, accumulated term by
    // term (|a + b| <= |a| + |b| keeps a Gershgorin bound rigorous) without assembling K; cells
    // with the same code share one reference matrix. Rows are accumulated in lattice order.
    static std::vector<double> absolute_row_sums(const LatticeStiffness &stiffness);
  };
} // namespace dsem
