// History variables of a lattice besides displacements: per-sphere plastic strain and
// equivalent plastic strain (j2), per-bond plastic elongation (spring plasticity), and the plastic
// work done so far. Committed and trial copies of it let static Newton iterate from the last
// converged state while explicit steps commit every step.
#pragma once

#include <vector>

namespace dsem
{
  struct LatticeState
  {
    std::vector<double> plastic_strain;             // j2: 6 per sphere (xx, yy, zz, yz, xz, xy)
    std::vector<double> equivalent_plastic_strain;  // j2: 1 per sphere
    std::vector<double> bond_plastic_elongation;    // spring: 9 per sphere (forward bonds)
    double plastic_work = 0;                        // dissipated by plastic flow [J]

    bool empty() const { return plastic_strain.empty() && bond_plastic_elongation.empty(); }
  };
} // namespace dsem
