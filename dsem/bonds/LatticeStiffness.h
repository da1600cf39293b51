// The stiffness of every bond and cell of a lattice, for one stiffness model and boundary rule.
//
// Bonds and cells take few distinct stiffnesses (interior, face, edge, ... per family), so each
// stores a one-byte code into a small table: the force loops stream 9 + 1 bytes per sphere
// instead of doubles. Code 0 always means "absent".
//
// classic: per-bond normal and tangential springs. objective: per-bond central springs plus, per
// cell, the volumetric modulus and the rotation-free tangential coefficients c_dir of its 9 bond
// directions (cell energy 1/2 sum_dir c_dir (|E n|^2 - (n.E n)^2) with E the cell's
// Green-Lagrange strain), which under uniform strain equals the tangential springs' energy.
#pragma once

#include "dsem/bonds/BoundaryRule.h"
#include "dsem/calibration/SpringConstants.h"
#include "dsem/calibration/StiffnessModel.h"
#include "dsem/lattice/CubicLattice.h"

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace dsem
{
  class LatticeStiffness
  {
  public:
    using CellTangential = std::array<double, CubicLattice::n_directions>;

    LatticeStiffness(const CubicLattice &lattice, const SpringConstants &interior, StiffnessModel model,
                     BoundaryRule rule);

    // Multiplies bond stiffnesses by factor(s, d) (boundary-rule refinements such as the
    // through-thickness calibration). Re-encodes the tables.
    void scale_bonds(const std::function<double(std::size_t s, int d)> &normal_factor,
                     const std::function<double(std::size_t s, int d)> &tangential_factor);
    // Multiplies the cell terms (volumetric and tangential) of cell c by factor(c).
    void scale_cells(const std::function<double(std::size_t cell)> &factor);
    // Re-derives codes after bonds were removed from the lattice (fracture, cracks).
    void rebuild();

    StiffnessModel model() const { return model_; }
    BoundaryRule rule() const { return rule_; }
    const SpringConstants &interior() const { return interior_; }
    const CubicLattice &lattice() const { return lattice_; }

    // Bond codes are stored direction by direction (code of bond (s, d) at d n + s), so that the
    // force loops read them contiguously along lattice rows.
    std::uint8_t code(std::size_t s, int d) const { return bond_codes_[d * lattice_.n_spheres() + s]; }
    double normal(std::size_t s, int d) const { return normal_table_[code(s, d)]; }
    double tangential(std::size_t s, int d) const { return tangential_table_[code(s, d)]; }
    double volumetric(std::size_t cell) const { return volumetric_table_[cell_codes_[cell]]; }
    const CellTangential &cell_tangential(std::size_t cell) const { return cell_tangential_table_[cell_codes_[cell]]; }

    const std::vector<std::uint8_t> &bond_codes() const { return bond_codes_; }
    const std::vector<std::uint8_t> &cell_codes() const { return cell_codes_; }
    // Per lattice row (the spheres of one (y, z) grid line, row = j + n_y k): the code that all
    // bonds of direction d starting in the row share apart from the row's first and last (on the
    // x faces), at d n_rows + row, or 0 when they differ; the same for the row's cells. Lets the
    // row kernel expand a row's stiffness without a lookup per bond.
    const std::vector<std::uint8_t> &row_interior_bond_codes() const { return row_interior_bond_codes_; }
    const std::vector<std::uint8_t> &row_interior_cell_codes() const { return row_interior_cell_codes_; }
    // Per lattice row: 1 when a bond or cell starts in it (0: a row of empty sites, or cut off
    // from everything; the row kernel skips it).
    const std::vector<std::uint8_t> &row_has_terms() const { return row_has_terms_; }
    // Per lattice row: 1 when a bond starts or ends in it (the rows whose spheres a bond loop
    // reads or writes).
    const std::vector<std::uint8_t> &row_is_bonded() const { return row_is_bonded_; }
    const std::vector<double> &normal_table() const { return normal_table_; }
    const std::vector<double> &tangential_table() const { return tangential_table_; }
    const std::vector<double> &volumetric_table() const { return volumetric_table_; }
    const std::vector<CellTangential> &cell_tangential_table() const { return cell_tangential_table_; }

    bool has_bond_tangential() const { return has_bond_tangential_; }
    bool has_cell_volumetric() const { return has_cell_volumetric_; }
    bool has_cell_tangential() const { return has_cell_tangential_; }

    // Boundary-rule factor of bond (s, d) against the interior.
    double rule_factor(std::size_t s, int d) const;

  private:
    void encode(const std::vector<double> &kn, const std::vector<double> &ks);
    void summarise_rows();

    const CubicLattice &lattice_;
    SpringConstants interior_;
    StiffnessModel model_;
    BoundaryRule rule_;
    std::vector<double> normal_scale_, tangential_scale_; // per bond, from scale_bonds (empty = 1)
    std::vector<double> cell_scale_;                      // per cell, from scale_cells (empty = 1)
    std::vector<std::uint8_t> bond_codes_, cell_codes_;
    std::vector<std::uint8_t> row_interior_bond_codes_, row_interior_cell_codes_, row_has_terms_,
      row_is_bonded_;
    std::vector<double> normal_table_, tangential_table_, volumetric_table_;
    std::vector<CellTangential> cell_tangential_table_;
    bool has_bond_tangential_ = false, has_cell_volumetric_ = false, has_cell_tangential_ = false;
  };
} // namespace dsem
