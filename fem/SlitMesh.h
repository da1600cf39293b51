// Cuts the scene's pre-existing cracks into a hexahedral coarse mesh: the mesh vertices that lie on
// a crack are doubled, except those on its tip lines inside the body, and the cells on the
// positive side of the crack take the copies. The crack faces become boundary (free), the tip
// lines stay shared, so a box mesh models a slit with no Gmsh mesh. Each crack must be made of
// cell faces: axis-aligned, its plane a mesh plane and its ends on mesh lines.
#pragma once

#include "dsem/model/Crack.h"

#include <deal.II/grid/tria.h>

#include <array>
#include <vector>

namespace fem
{
  class SlitMesh
  {
  public:
    // lower/upper: the body's bounding box; tolerance: a length far below the cell size.
    // Throws dsem::InputError (parameter Geometry/cracks) for a crack that is not made of cell faces.
    static void cut(dealii::Triangulation<3> &mesh, const std::vector<dsem::Crack> &cracks,
                    const std::array<double, 3> &lower, const std::array<double, 3> &upper, double tolerance);

  private:
    static void cut_one(dealii::Triangulation<3> &mesh, const dsem::Crack &crack, const std::array<double, 3> &lower,
                        const std::array<double, 3> &upper, double tolerance);
  };
} // namespace fem
