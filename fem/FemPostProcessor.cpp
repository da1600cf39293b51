#include "fem/FemPostProcessor.h"
#include "fem/XdmfFieldSeries.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_dgq.h>
#include <deal.II/fe/fe_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/numerics/data_out.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace fem
{
  using namespace dealii;

  namespace
  {
    constexpr unsigned int n_fields = 8; // sxx syy szz sxy sxz syz von_mises plastic_strain
    constexpr unsigned int n_values = 3 + n_fields;
    using Packed = Tensor<1, n_values>;

    // SymmetricTensor <-> the field order above.
    const std::array<std::pair<unsigned int, unsigned int>, 6> stress_index{
      {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}}};
  } // namespace

  const std::vector<std::string> &FemPostProcessor::field_names()
  {
    static const std::vector<std::string> names{"stress_xx", "stress_yy", "stress_zz", "stress_xy",
                                                "stress_xz", "stress_yz", "von_mises", "plastic_strain"};
    return names;
  }

  FemPostProcessor::FemPostProcessor(const SolidMechanicsProblem &problem)
    : problem_(problem)
    , dg_fe_(FE_DGQ<3>(problem.settings().degree), n_fields)
  {
    dg_dof_handler_.reinit(problem.triangulation());
    dg_dof_handler_.distribute_dofs(dg_fe_);
    const IndexSet owned = dg_dof_handler_.locally_owned_dofs();
    IndexSet relevant;
    DoFTools::extract_locally_relevant_dofs(dg_dof_handler_, relevant);
    dg_owned_.reinit(owned, problem.mpi_communicator());
    dg_ghosted_.reinit(owned, relevant, problem.mpi_communicator());
    const FE_DGQ<3> scalar(problem.settings().degree);
    projection_.reinit(scalar.n_dofs_per_cell(), problem.quadrature().size());
    FETools::compute_projection_from_quadrature_points_matrix(scalar, problem.quadrature(), problem.quadrature(),
                                                              projection_);
  }

  FemPostProcessor::~FemPostProcessor()
  {
    caches_.clear();
    dg_dof_handler_.clear();
  }

  void FemPostProcessor::update()
  {
    const unsigned int n_q = problem_.quadrature().size();
    const unsigned int n_base = projection_.m();
    std::vector<Vector<double>> at_points(n_fields, Vector<double>(n_q));
    Vector<double> coefficients(n_base);
    std::vector<types::global_dof_index> dofs(dg_fe_.n_dofs_per_cell());
    for (const auto &cell : dg_dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const typename DoFHandler<3>::active_cell_iterator fe_cell(&problem_.triangulation(), cell->level(),
                                                                    cell->index(), &problem_.dof_handler());
          const auto data = problem_.quadrature_point_data(fe_cell);
          for (unsigned int q = 0; q < n_q; ++q)
            {
              const SymmetricTensor<2, 3> &s = data[q]->committed_stress;
              for (unsigned int c = 0; c < 6; ++c)
                at_points[c](q) = s[stress_index[c].first][stress_index[c].second];
              at_points[6](q) = J2Plasticity::von_mises_stress(s);
              at_points[7](q) = data[q]->committed.equivalent_plastic_strain;
            }
          cell->get_dof_indices(dofs);
          for (unsigned int c = 0; c < n_fields; ++c)
            {
              projection_.vmult(coefficients, at_points[c]);
              for (unsigned int i = 0; i < n_base; ++i)
                dg_owned_(dofs[dg_fe_.component_to_system_index(c, i)]) = coefficients(i);
            }
        }
    dg_owned_.compress(VectorOperation::insert);
    dg_ghosted_ = dg_owned_;
  }

  unsigned int FemPostProcessor::register_points(const std::vector<Point<3>> &points)
  {
    auto cache = std::make_unique<Utilities::MPI::RemotePointEvaluation<3>>(1e-8, true);
    cache->reinit(points, problem_.triangulation(), problem_.mapping());
    caches_.push_back(std::move(cache));
    cache_sizes_.push_back(points.size());
    return caches_.size() - 1;
  }

  bool FemPostProcessor::all_points_found(unsigned int id) const
  {
    return caches_.at(id)->all_points_found();
  }

  std::vector<FemPostProcessor::PointSample> FemPostProcessor::sample(unsigned int id) const
  {
    return sample(*caches_.at(id), cache_sizes_.at(id));
  }

  std::vector<FemPostProcessor::PointSample> FemPostProcessor::sample(const std::vector<Point<3>> &points) const
  {
    Utilities::MPI::RemotePointEvaluation<3> cache(1e-8, true);
    cache.reinit(points, problem_.triangulation(), problem_.mapping());
    return sample(cache, points.size());
  }

  std::vector<FemPostProcessor::PointSample>
  FemPostProcessor::sample(const Utilities::MPI::RemotePointEvaluation<3> &cache, unsigned int n_points) const
  {
    const auto &fe = problem_.fe();
    std::vector<Packed> values, buffer;
    const std::function<void(const ArrayView<Packed> &, const Utilities::MPI::RemotePointEvaluation<3>::CellData &)>
      evaluate = [&](const ArrayView<Packed> &out, const Utilities::MPI::RemotePointEvaluation<3>::CellData &cell_data) {
        for (unsigned int c = 0; c < cell_data.cells.size(); ++c)
          {
            const unsigned int begin = cell_data.reference_point_ptrs[c], end = cell_data.reference_point_ptrs[c + 1];
            const std::vector<Point<3>> unit_points(cell_data.reference_point_values.begin() + begin,
                                                    cell_data.reference_point_values.begin() + end);
            const Quadrature<3> quadrature(unit_points);
            const typename DoFHandler<3>::active_cell_iterator fe_cell(&problem_.triangulation(),
                                                                      cell_data.cells[c].first,
                                                                      cell_data.cells[c].second,
                                                                      &problem_.dof_handler());
            const typename DoFHandler<3>::active_cell_iterator dg_cell(&problem_.triangulation(),
                                                                      cell_data.cells[c].first,
                                                                      cell_data.cells[c].second, &dg_dof_handler_);
            FEValues<3> u_values(problem_.mapping(), fe, quadrature, update_values);
            FEValues<3> s_values(problem_.mapping(), dg_fe_, quadrature, update_values);
            u_values.reinit(fe_cell);
            s_values.reinit(dg_cell);
            std::vector<Vector<double>> u(unit_points.size(), Vector<double>(3));
            std::vector<Vector<double>> s(unit_points.size(), Vector<double>(n_fields));
            u_values.get_function_values(problem_.ghosted_solution(), u);
            s_values.get_function_values(dg_ghosted_, s);
            for (unsigned int p = 0; p < unit_points.size(); ++p)
              {
                Packed packed;
                for (unsigned int d = 0; d < 3; ++d)
                  packed[d] = u[p](d);
                for (unsigned int k = 0; k < n_fields; ++k)
                  packed[3 + k] = s[p](k);
                out[begin + p] = packed;
              }
          }
      };
    cache.evaluate_and_process<Packed>(values, buffer, evaluate);

    std::vector<PointSample> samples(n_points);
    const std::vector<unsigned int> &ptrs = cache.get_point_ptrs();
    for (unsigned int i = 0; i < n_points; ++i)
      {
        PointSample &s = samples[i];
        if (i + 1 >= ptrs.size() || ptrs[i + 1] == ptrs[i])
          {
            const double nan = std::numeric_limits<double>::quiet_NaN();
            for (unsigned int d = 0; d < 3; ++d)
              s.displacement[d] = nan;
            s.von_mises = s.plastic_strain = nan;
            continue;
          }
        const Packed &v = values[ptrs[i]];
        s.found = true;
        for (unsigned int d = 0; d < 3; ++d)
          s.displacement[d] = v[d];
        for (unsigned int c = 0; c < 6; ++c)
          s.stress[stress_index[c].first][stress_index[c].second] = v[3 + c];
        s.von_mises = v[9];
        s.plastic_strain = v[10];
      }
    return samples;
  }

  namespace
  {
    // Reference direction k along which the cell's x_axis varies, when x_axis depends on xi_k
    // only; -1 otherwise. left/right: x_axis on the faces xi_k = 0 and 1.
    int cut_direction(const DoFHandler<3>::active_cell_iterator &cell, unsigned int axis, double tol, double &left,
                      double &right)
    {
      for (int k = 0; k < 3; ++k)
        {
          double lo_min = std::numeric_limits<double>::max(), lo_max = -lo_min, hi_min = lo_min, hi_max = -lo_min;
          for (const unsigned int v : cell->vertex_indices())
            {
              const double x = cell->vertex(v)[axis];
              if (((v >> k) & 1) == 0)
                lo_min = std::min(lo_min, x), lo_max = std::max(lo_max, x);
              else
                hi_min = std::min(hi_min, x), hi_max = std::max(hi_max, x);
            }
          if (lo_max - lo_min <= tol && hi_max - hi_min <= tol && std::abs(hi_min - lo_min) > tol)
            {
              left = 0.5 * (lo_min + lo_max);
              right = 0.5 * (hi_min + hi_max);
              return k;
            }
        }
      return -1;
    }

    bool crosses(const DoFHandler<3>::active_cell_iterator &cell, unsigned int axis, double position, double tol)
    {
      double lo = std::numeric_limits<double>::max(), hi = -lo;
      for (const unsigned int v : cell->vertex_indices())
        lo = std::min(lo, cell->vertex(v)[axis]), hi = std::max(hi, cell->vertex(v)[axis]);
      return position >= lo - tol && position <= hi + tol;
    }
  } // namespace

  std::string FemPostProcessor::check_section(unsigned int axis, double position) const
  {
    if (axis > 2)
      return "the axis must be x, y or z";
    const double tol = problem_.geometric_tolerance();
    if (position < problem_.lower_bounds()[axis] - tol || position > problem_.upper_bounds()[axis] + tol)
      return "the plane lies outside the body [" + std::to_string(problem_.lower_bounds()[axis]) + ", " +
             std::to_string(problem_.upper_bounds()[axis]) + "]";
    unsigned int oblique = 0;
    for (const auto &cell : dg_dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned() && crosses(cell, axis, position, tol))
        {
          double left, right;
          if (cut_direction(cell, axis, tol, left, right) < 0)
            ++oblique;
        }
    if (Utilities::MPI::sum(oblique, problem_.mpi_communicator()) > 0)
      return "the plane cuts cells obliquely (it must be parallel to a pair of faces of every cell it crosses)";
    return "";
  }

  Tensor<1, 3> FemPostProcessor::section_force(unsigned int axis, double position) const
  {
    const std::string problem_text = check_section(axis, position);
    if (!problem_text.empty())
      throw std::invalid_argument("section " + std::string(1, char('x' + axis)) + " = " + std::to_string(position) +
                                  ": " + problem_text);
    const double tol = problem_.geometric_tolerance();
    const unsigned int n_1d = problem_.settings().degree + 2;
    const QGauss<1> gauss(n_1d);
    Tensor<1, 3> force;
    for (const auto &cell : dg_dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned() && crosses(cell, axis, position, tol))
        {
          double left = 0, right = 0;
          const int k = cut_direction(cell, axis, tol, left, right);
          double c = (position - left) / (right - left);
          double share = 1;
          // A cut on a face shared with a neighbour: half from each side.
          for (unsigned int side = 0; side < 2; ++side)
            if (std::abs(c - side) * std::abs(right - left) <= tol)
              {
                c = side;
                if (!cell->face(2 * k + side)->at_boundary())
                  share = 0.5;
              }
          if (c < 0 || c > 1)
            continue;
          const int i = (k + 1) % 3, j = (k + 2) % 3;
          std::vector<Point<3>> points;
          std::vector<double> weights;
          for (unsigned int a = 0; a < n_1d; ++a)
            for (unsigned int b = 0; b < n_1d; ++b)
              {
                Point<3> p;
                p[k] = c;
                p[i] = gauss.point(a)[0];
                p[j] = gauss.point(b)[0];
                points.push_back(p);
                weights.push_back(gauss.weight(a) * gauss.weight(b));
              }
          const Quadrature<3> quadrature(points, weights);
          FEValues<3> values(problem_.mapping(), dg_fe_, quadrature, update_values | update_jacobians);
          values.reinit(cell);
          std::vector<Vector<double>> s(points.size(), Vector<double>(n_fields));
          values.get_function_values(dg_ghosted_, s);
          for (unsigned int q = 0; q < points.size(); ++q)
            {
              Tensor<1, 3> ei, ej;
              ei[i] = 1;
              ej[j] = 1;
              const Tensor<1, 3> area =
                cross_product_3d(apply_transformation(values.jacobian(q), ei), apply_transformation(values.jacobian(q), ej));
              const double da = std::abs(area[axis]) * weights[q] * share;
              SymmetricTensor<2, 3> sigma;
              for (unsigned int m = 0; m < 6; ++m)
                sigma[stress_index[m].first][stress_index[m].second] = s[q](m);
              for (unsigned int d = 0; d < 3; ++d)
                force[d] += sigma[d][axis] * da;
            }
        }
    return Utilities::MPI::sum(force, problem_.mpi_communicator());
  }

  bool FemPostProcessor::plane_on_cell_faces(unsigned int axis, double position) const
  {
    if (!check_section(axis, position).empty())
      return false;
    const double tol = problem_.geometric_tolerance();
    unsigned int cut_inside = 0;
    for (const auto &cell : dg_dof_handler_.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          double lo = std::numeric_limits<double>::max(), hi = -lo;
          for (const unsigned int v : cell->vertex_indices())
            lo = std::min(lo, cell->vertex(v)[axis]), hi = std::max(hi, cell->vertex(v)[axis]);
          if (position > lo + tol && position < hi - tol)
            ++cut_inside;
        }
    return Utilities::MPI::sum(cut_inside, problem_.mpi_communicator()) == 0;
  }

  Tensor<1, 3> FemPostProcessor::section_force_from_nodal_forces(unsigned int axis, double position) const
  {
    if (!plane_on_cell_faces(axis, position))
      throw std::invalid_argument("section " + std::string(1, char('x' + axis)) + " = " + std::to_string(position) +
                                  ": nodal-force resultants need a plane on cell faces");
    const double tol = problem_.geometric_tolerance();
    const auto &fe = problem_.fe();
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    Vector<double> internal, external;
    Tensor<1, 3> force;
    for (const auto &cell : problem_.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
        {
          double hi = -std::numeric_limits<double>::max();
          bool touches = false;
          for (const unsigned int v : cell->vertex_indices())
            {
              hi = std::max(hi, cell->vertex(v)[axis]);
              touches = touches || std::abs(cell->vertex(v)[axis] - position) <= tol;
            }
          if (!touches || hi > position + tol)
            continue; // not a cell on the negative side of the plane
          problem_.cell_forces(cell, internal, external);
          cell->get_dof_indices(dofs);
          for (unsigned int i = 0; i < dofs.size(); ++i)
            if (std::abs(problem_.support_point(dofs[i])[axis] - position) <= tol && !problem_.is_constrained(dofs[i]))
              force[fe.system_to_component_index(i).first] += internal(i) - external(i);
        }
    return Utilities::MPI::sum(force, problem_.mpi_communicator());
  }

  std::vector<FemPostProcessor::CellPlasticity> FemPostProcessor::cell_plasticity() const
  {
    std::vector<CellPlasticity> cells;
    FEValues<3> fe_values(problem_.mapping(), problem_.fe(), problem_.quadrature(), update_JxW_values);
    for (const auto &cell : problem_.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          const auto data = problem_.quadrature_point_data(cell);
          CellPlasticity c;
          c.centre = cell->center();
          for (unsigned int q = 0; q < data.size(); ++q)
            {
              const double alpha = data[q]->committed.equivalent_plastic_strain;
              c.volume += fe_values.JxW(q);
              c.mean_plastic_strain += alpha * fe_values.JxW(q);
              c.max_plastic_strain = std::max(c.max_plastic_strain, alpha);
            }
          c.mean_plastic_strain /= c.volume;
          cells.push_back(c);
        }
    return cells;
  }

  double FemPostProcessor::plastic_volume(double threshold) const
  {
    FEValues<3> fe_values(problem_.mapping(), problem_.fe(), problem_.quadrature(), update_JxW_values);
    double volume = 0;
    for (const auto &cell : problem_.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          const auto data = problem_.quadrature_point_data(cell);
          for (unsigned int q = 0; q < data.size(); ++q)
            if (data[q]->committed.equivalent_plastic_strain > threshold)
              volume += fe_values.JxW(q);
        }
    return Utilities::MPI::sum(volume, problem_.mpi_communicator());
  }

  double FemPostProcessor::max_plastic_strain() const
  {
    double m = 0;
    for (const auto &cell : problem_.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto &q : problem_.quadrature_point_data(cell))
          m = std::max(m, q->committed.equivalent_plastic_strain);
    return Utilities::MPI::max(m, problem_.mpi_communicator());
  }

  double FemPostProcessor::max_von_mises() const
  {
    double m = 0;
    for (const auto &cell : problem_.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto &q : problem_.quadrature_point_data(cell))
          m = std::max(m, J2Plasticity::von_mises_stress(q->committed_stress));
    return Utilities::MPI::max(m, problem_.mpi_communicator());
  }

  unsigned int FemPostProcessor::n_field_outputs() const { return fields_ ? fields_->n_written() : 0; }

  void FemPostProcessor::write_fields(const std::filesystem::path &directory, const std::string &name, double time)
  {
    const MPI_Comm comm = problem_.mpi_communicator();
    DataOut<3> data_out;
    data_out.attach_dof_handler(problem_.dof_handler());
    const std::vector<std::string> u_names(3, "displacement");
    const std::vector<DataComponentInterpretation::DataComponentInterpretation> u_kind(
      3, DataComponentInterpretation::component_is_part_of_vector);
    data_out.add_data_vector(problem_.ghosted_solution(), u_names, DataOut<3>::type_dof_data, u_kind);
    data_out.add_data_vector(dg_dof_handler_, dg_ghosted_, field_names());
    Vector<float> rank(problem_.triangulation().n_active_cells());
    rank = static_cast<float>(Utilities::MPI::this_mpi_process(comm));
    data_out.add_data_vector(rank, "mpi_rank", DataOut<3>::type_cell_data);
    data_out.build_patches(problem_.mapping(), problem_.settings().degree);

    if (!fields_)
      fields_ = std::make_unique<XdmfFieldSeries>(directory, name, comm);
    fields_->write(data_out, time);
  }
} // namespace fem
