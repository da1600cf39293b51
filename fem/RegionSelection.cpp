#include "fem/RegionSelection.h"

#include "dsem/base/InputError.h"
#include "fem/MpiGather.h"
#include "fem/SolidMechanicsProblem.h"

#include <deal.II/base/geometry_info.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace fem
{
  using namespace dealii;

  namespace
  {
    std::array<double, 3> as_array(const Point<3> &p) { return {{p[0], p[1], p[2]}}; }
  } // namespace

  const char *RegionSelection::measure_name(Measure m)
  {
    switch (m)
      {
      case Measure::point:
        return "point";
      case Measure::nodes:
        return "nodes";
      case Measure::line:
        return "line";
      case Measure::surface:
        return "surface";
      case Measure::volume:
        return "volume";
      }
    return "?";
  }

  RegionSelection::RegionSelection(const dsem::Region &region, const SolidMechanicsProblem &problem,
                                   const std::string &parameter, bool with_weights)
    : region_(region)
  {
    select_dofs(problem, parameter);
    if (with_weights)
      compute_weights(problem);
  }

  bool RegionSelection::contains(const std::array<double, 3> &x, const SolidMechanicsProblem &problem) const
  {
    const double tol = problem.geometric_tolerance();
    switch (region_.kind)
      {
      case dsem::Region::Kind::all:
        return true;
      case dsem::Region::Kind::face:
        {
          const double plane = region_.side == 0 ? problem.lower_bounds()[region_.axis] : problem.upper_bounds()[region_.axis];
          return std::abs(x[region_.axis] - plane) <= tol;
        }
      case dsem::Region::Kind::box:
        return region_.box_contains(x, tol);
      case dsem::Region::Kind::point:
        {
          double d2 = 0;
          for (int d = 0; d < 3; ++d)
            d2 += (x[d] - nearest_point_[d]) * (x[d] - nearest_point_[d]);
          return std::sqrt(d2) <= tol;
        }
      }
    return false;
  }

  void RegionSelection::select_dofs(const SolidMechanicsProblem &problem, const std::string &parameter)
  {
    const MPI_Comm comm = problem.mpi_communicator();
    const IndexSet &relevant = problem.locally_relevant_dofs();
    if (region_.kind == dsem::Region::Kind::point)
      {
        // The nearest node over all ranks; ties broken by the smallest coordinates so every rank
        // picks the same one.
        std::array<double, 4> best{{std::numeric_limits<double>::max(), 0, 0, 0}};
        for (const auto dof : relevant)
          {
            const Point<3> &x = problem.support_point(dof);
            const double d = x.distance(Point<3>(region_.lower[0], region_.lower[1], region_.lower[2]));
            const std::array<double, 4> candidate{{d, x[0], x[1], x[2]}};
            if (candidate < best)
              best = candidate;
          }
        const std::vector<std::array<double, 4>> all = all_gather_array(comm, best);
        const double tol = problem.geometric_tolerance();
        double smallest = std::numeric_limits<double>::max();
        for (const auto &a : all)
          smallest = std::min(smallest, a[0]);
        bool have = false;
        std::array<double, 3> chosen{{0, 0, 0}};
        for (const auto &a : all)
          if (a[0] <= smallest + tol)
            {
              const std::array<double, 3> x{{a[1], a[2], a[3]}};
              if (!have || x < chosen)
                chosen = x;
              have = true;
            }
        nearest_point_ = chosen;
      }

    const IndexSet &owned = problem.locally_owned_dofs();
    std::size_t owned_nodes = 0;
    for (const auto dof : relevant)
      if (contains(as_array(problem.support_point(dof)), problem))
        {
          const unsigned int component = problem.dof_component(dof);
          dofs_.emplace_back(dof, component);
          if (component == 0 && owned.is_element(dof))
            ++owned_nodes;
        }
    n_nodes_ = Utilities::MPI::sum(owned_nodes, comm);
    if (n_nodes_ == 0)
      throw dsem::InputError(parameter, region_.text,
                             "a region that contains at least one node of the FE mesh (regions are closed with a "
                             "tolerance of " + std::to_string(problem.geometric_tolerance()) + " m)");
  }

  void RegionSelection::compute_weights(const SolidMechanicsProblem &problem)
  {
    const MPI_Comm comm = problem.mpi_communicator();
    const auto &fe = problem.fe();
    const auto &mapping = problem.mapping();
    const auto &dof_handler = problem.dof_handler();
    const unsigned int degree = problem.settings().degree;
    const unsigned int n_dofs = fe.n_dofs_per_cell();
    const double tol = problem.geometric_tolerance();
    weights_.reinit(problem.locally_owned_dofs(), comm);

    // What the region covers: see the header.
    enum class Entity
    {
      none,
      cells,
      faces,
      boundary_faces,
      lines
    } entity = Entity::none;
    switch (region_.kind)
      {
      case dsem::Region::Kind::point:
        measure_kind_ = Measure::point;
        break;
      case dsem::Region::Kind::face:
        measure_kind_ = Measure::surface;
        entity = Entity::boundary_faces;
        break;
      case dsem::Region::Kind::all:
        measure_kind_ = Measure::volume;
        entity = Entity::cells;
        break;
      case dsem::Region::Kind::box:
        {
          unsigned int n_flat = 0;
          for (int d = 0; d < 3; ++d)
            if (region_.upper[d] - region_.lower[d] <= 2 * tol)
              ++n_flat;
          measure_kind_ = n_flat == 0 ? Measure::volume : n_flat == 1 ? Measure::surface : n_flat == 2 ? Measure::line : Measure::nodes;
          entity = n_flat == 0 ? Entity::cells : n_flat == 1 ? Entity::faces : n_flat == 2 ? Entity::lines : Entity::none;
          break;
        }
      }

    auto inside = [&](const Point<3> &x) { return contains(as_array(x), problem); };
    std::vector<types::global_dof_index> dofs(n_dofs);
    Vector<double> cell_weights(n_dofs);
    double measure = 0;

    if (entity == Entity::cells)
      {
        FEValues<3> fe_values(mapping, fe, problem.quadrature(), update_values | update_JxW_values);
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              bool all_in = true;
              for (const unsigned int v : cell->vertex_indices())
                all_in = all_in && inside(cell->vertex(v));
              if (!all_in)
                continue;
              fe_values.reinit(cell);
              cell->get_dof_indices(dofs);
              cell_weights = 0;
              for (unsigned int q = 0; q < fe_values.n_quadrature_points; ++q)
                {
                  measure += fe_values.JxW(q);
                  for (unsigned int i = 0; i < n_dofs; ++i)
                    cell_weights(i) += fe_values.shape_value(i, q) * fe_values.JxW(q);
                }
              weights_.add(dofs, cell_weights);
            }
      }
    else if (entity == Entity::faces || entity == Entity::boundary_faces)
      {
        const QGauss<2> face_quadrature(degree + 1);
        FEFaceValues<3> face_values(mapping, fe, face_quadrature, update_values | update_JxW_values);
        const types::boundary_id id = 2 * region_.axis + region_.side;
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            for (const unsigned int f : cell->face_indices())
              {
                const auto face = cell->face(f);
                if (entity == Entity::boundary_faces && !(face->at_boundary() && face->boundary_id() == id))
                  continue;
                // An interior face is integrated once, by the cell with the smaller CellId.
                if (!face->at_boundary() && !(cell->id() < cell->neighbor(f)->id()))
                  continue;
                bool all_in = true;
                for (const unsigned int v : face->vertex_indices())
                  all_in = all_in && inside(face->vertex(v));
                if (!all_in)
                  continue;
                face_values.reinit(cell, f);
                cell->get_dof_indices(dofs);
                cell_weights = 0;
                for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                  {
                    measure += face_values.JxW(q);
                    for (unsigned int i = 0; i < n_dofs; ++i)
                      cell_weights(i) += face_values.shape_value(i, q) * face_values.JxW(q);
                  }
                weights_.add(dofs, cell_weights);
              }
      }
    else if (entity == Entity::lines)
      {
        // Lines inside the box; each integrated once, by the cell with the smallest CellId
        // among the (owned and ghost) cells sharing it.
        using Key = std::pair<unsigned int, unsigned int>;
        auto key_of = [](const auto &cell, unsigned int l) {
          const unsigned int a = cell->vertex_index(GeometryInfo<3>::line_to_cell_vertices(l, 0));
          const unsigned int b = cell->vertex_index(GeometryInfo<3>::line_to_cell_vertices(l, 1));
          return Key(std::min(a, b), std::max(a, b));
        };
        auto line_inside = [&](const auto &cell, unsigned int l) {
          return inside(cell->vertex(GeometryInfo<3>::line_to_cell_vertices(l, 0))) &&
                 inside(cell->vertex(GeometryInfo<3>::line_to_cell_vertices(l, 1)));
        };
        std::map<Key, CellId> first_cell;
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (!cell->is_artificial())
            for (unsigned int l = 0; l < GeometryInfo<3>::lines_per_cell; ++l)
              if (line_inside(cell, l))
                {
                  const Key k = key_of(cell, l);
                  const auto it = first_cell.find(k);
                  if (it == first_cell.end() || cell->id() < it->second)
                    first_cell[k] = cell->id();
                }
        const QGauss<1> line_quadrature(degree + 1);
        std::vector<std::unique_ptr<FEValues<3>>> line_values;
        for (unsigned int l = 0; l < GeometryInfo<3>::lines_per_cell; ++l)
          {
            const Point<3> a = GeometryInfo<3>::unit_cell_vertex(GeometryInfo<3>::line_to_cell_vertices(l, 0));
            const Point<3> b = GeometryInfo<3>::unit_cell_vertex(GeometryInfo<3>::line_to_cell_vertices(l, 1));
            std::vector<Point<3>> points;
            for (unsigned int q = 0; q < line_quadrature.size(); ++q)
              points.push_back(a + line_quadrature.point(q)[0] * (b - a));
            line_values.push_back(std::make_unique<FEValues<3>>(mapping, fe, Quadrature<3>(points, line_quadrature.get_weights()),
                                                                update_values | update_jacobians));
          }
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            for (unsigned int l = 0; l < GeometryInfo<3>::lines_per_cell; ++l)
              if (line_inside(cell, l) && first_cell.at(key_of(cell, l)) == cell->id())
                {
                  FEValues<3> &values = *line_values[l];
                  values.reinit(cell);
                  const Point<3> a = GeometryInfo<3>::unit_cell_vertex(GeometryInfo<3>::line_to_cell_vertices(l, 0));
                  const Point<3> b = GeometryInfo<3>::unit_cell_vertex(GeometryInfo<3>::line_to_cell_vertices(l, 1));
                  const Tensor<1, 3> tangent = b - a;
                  cell->get_dof_indices(dofs);
                  cell_weights = 0;
                  for (unsigned int q = 0; q < line_quadrature.size(); ++q)
                    {
                      const double dl =
                        apply_transformation(values.jacobian(q), tangent).norm() * line_quadrature.weight(q);
                      measure += dl;
                      for (unsigned int i = 0; i < n_dofs; ++i)
                        cell_weights(i) += values.shape_value(i, q) * dl;
                    }
                  weights_.add(dofs, cell_weights);
                }
      }
    weights_.compress(VectorOperation::add);
    measure_ = Utilities::MPI::sum(measure, comm);

    if (measure_ > 0)
      {
        weights_ /= measure_;
      }
    else
      {
        // A point, or a box without a whole entity of its kind: the plain mean over its nodes.
        if (measure_kind_ != Measure::point)
          measure_kind_ = Measure::nodes;
        measure_ = 1.0;
        weights_ = 0;
        for (const auto &[dof, component] : dofs_)
          if (problem.locally_owned_dofs().is_element(dof))
            weights_(dof) = 1.0 / n_nodes_;
        weights_.compress(VectorOperation::insert);
      }
    has_weights_ = true;
  }
} // namespace fem
