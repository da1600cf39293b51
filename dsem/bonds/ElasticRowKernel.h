// The elastic force loop written for speed (issue 8): lattice rows along x are processed as
// contiguous vectors (implicit neighbour offsets; one-byte stiffness codes expanded into values
// once per row, most rows being one code apart from their ends; a missing bond is a zero
// stiffness, so the loops have no branches and vectorise), and rows are
// distributed over threads in two colours of slabs so that no two threads ever write the same
// sphere (forward bonds and cells reach one row or plane beyond their own). Elastic lattices only;
// plasticity and fracture use the general loop in InternalForce.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/bonds/LatticeStiffness.h"

namespace dsem
{
  class ElasticRowKernel
  {
  public:
    // Overwrites f with the internal force; returns the strain energy.
    template <bool classic, bool volumetric, bool tangential>
    static double compute(const LatticeStiffness &stiffness, const VectorField &u, VectorField &f);
  };
} // namespace dsem
