#include "fem/SlitMesh.h"

#include "dsem/base/InputError.h"

#include <deal.II/grid/tria_description.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace fem
{
  using namespace dealii;

  namespace
  {
    // The axis a unit vector is parallel to, or -1.
    int axis_of(const std::array<double, 3> &v)
    {
      for (int d = 0; d < 3; ++d)
        if (std::abs(std::abs(v[d]) - 1) < 1e-12)
          return d;
      return -1;
    }
  } // namespace

  void SlitMesh::cut(Triangulation<3> &mesh, const std::vector<dsem::Crack> &cracks, const std::array<double, 3> &lower,
                     const std::array<double, 3> &upper, double tolerance)
  {
    for (const dsem::Crack &crack : cracks)
      cut_one(mesh, crack, lower, upper, tolerance);
  }

  void SlitMesh::cut_one(Triangulation<3> &mesh, const dsem::Crack &crack, const std::array<double, 3> &lower,
                         const std::array<double, 3> &upper, double tolerance)
  {
    const std::string parameter = "Geometry/cracks";
    const int n_axis = axis_of(crack.normal), t_axis = axis_of(crack.tangent);
    if (n_axis < 0 || t_axis < 0)
      throw dsem::InputError(parameter, crack.text,
                             "with the FEM box mesh, a crack whose normal and direction are coordinate axes (give a "
                             "Gmsh mesh that contains an inclined crack: FEM/mesh file)");
    const int b_axis = 3 - n_axis - t_axis;
    // The crack's extent along each axis, clipped to the body.
    std::array<double, 3> from, to;
    from[n_axis] = to[n_axis] = crack.centre[n_axis];
    from[t_axis] = crack.centre[t_axis] - crack.half_length, to[t_axis] = crack.centre[t_axis] + crack.half_length;
    from[b_axis] = crack.centre[b_axis] - crack.half_width, to[b_axis] = crack.centre[b_axis] + crack.half_width;
    for (int d = 0; d < 3; ++d)
      from[d] = std::max(from[d], lower[d]), to[d] = std::min(to[d], upper[d]);

    // An end of the crack inside the body is a tip line: its vertices stay shared.
    auto on_crack = [&](const Point<3> &p) {
      for (int d = 0; d < 3; ++d)
        if (p[d] < from[d] - tolerance || p[d] > to[d] + tolerance)
          return false;
      return true;
    };
    auto on_tip = [&](const Point<3> &p) {
      for (const int d : {t_axis, b_axis})
        for (const double end : {from[d], to[d]})
          if (std::abs(p[d] - end) <= tolerance && std::abs(end - lower[d]) > tolerance &&
              std::abs(end - upper[d]) > tolerance)
            return true;
      return false;
    };

    std::vector<Point<3>> vertices = mesh.get_vertices();
    std::vector<CellData<3>> cells;
    double crack_face_area = 0;
    for (const auto &cell : mesh.active_cell_iterators())
      {
        CellData<3> data;
        for (const unsigned int v : cell->vertex_indices())
          data.vertices[v] = cell->vertex_index(v);
        data.material_id = cell->material_id();
        cells.push_back(data);
        if (cell->center()[n_axis] > crack.centre[n_axis])
          for (const unsigned int f : cell->face_indices())
            {
              bool all_on = true;
              for (const unsigned int v : cell->face(f)->vertex_indices())
                all_on = all_on && on_crack(cell->face(f)->vertex(v));
              if (all_on)
                crack_face_area += cell->face(f)->measure();
            }
      }
    const double area = (to[t_axis] - from[t_axis]) * (to[b_axis] - from[b_axis]);
    if (!(area > 0) || std::abs(crack_face_area - area) > 1e-6 * area)
      {
        std::ostringstream allowed;
        allowed << "with the FEM box mesh, a crack made of cell faces: its plane and its ends on mesh planes "
                << "(choose FEM/subdivisions so the cell size divides the crack's position and length; the "
                << "cell faces found on this crack cover " << crack_face_area << " of its " << area << " m^2)";
        throw dsem::InputError(parameter, crack.text, allowed.str());
      }

    std::map<unsigned int, unsigned int> copy_of;
    const unsigned int n_original = vertices.size();
    for (unsigned int v = 0; v < n_original; ++v)
      if (on_crack(vertices[v]) && !on_tip(vertices[v]))
        {
          copy_of[v] = vertices.size();
          vertices.push_back(vertices[v]);
        }
    auto cell = mesh.begin_active();
    for (CellData<3> &data : cells)
      {
        if (cell->center()[n_axis] > crack.centre[n_axis])
          for (unsigned int &v : data.vertices)
            if (const auto it = copy_of.find(v); it != copy_of.end())
              v = it->second;
        ++cell;
      }
    mesh.clear();
    mesh.create_triangulation(vertices, cells, SubCellData());
  }
} // namespace fem
