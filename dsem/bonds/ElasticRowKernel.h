// The elastic force loop written for speed (issue 8): lattice rows along x are processed as
// contiguous vectors (implicit neighbour offsets; one-byte stiffness codes expanded into values
// once per row, most rows being one code apart from their ends; a missing bond is a zero
// stiffness, so the loops have no branches and vectorise), and rows are
// distributed over threads in two colours of slabs so that no two threads ever write the same
// sphere (forward bonds and cells reach one row or plane beyond their own). Elastic lattices, and
// j2 lattices whose cells have no tangential term: a bond's spring then acts on its elastic
// elongation, the elongation less X . e_p X / l for the mean plastic strain e_p of its two
// spheres, and may add -dW/de_p to each sphere (InternalForce::Context::plastic_conjugate).
// Spring plasticity, tangential cells with j2, and fracture use the general loop in InternalForce.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/bonds/LatticeStiffness.h"

namespace dsem
{
  class ElasticRowKernel
  {
  public:
    // j2: the plastic strains (xx yy zz yz xz xy) and where -dW/de_p is added (zeroed by the
    // caller; may be null), both by component: component q of sphere s at [q n + s], n the
    // lattice's sites (LatticeState keeps 6 per sphere interleaved; InternalForce transposes).
    struct PlasticStrains
    {
      const double *strain = nullptr;
      double *conjugate = nullptr;
    };

    // Overwrites f with the internal force; returns the strain energy. j2: objective springs only
    // (classic = tangential = false), `plastic` as above; conjugate: plastic.conjugate is set.
    template <bool classic, bool volumetric, bool tangential, bool j2 = false, bool conjugate = false>
    static double compute(const LatticeStiffness &stiffness, const VectorField &u, VectorField &f,
                          const PlasticStrains &plastic = {});
  };
} // namespace dsem
