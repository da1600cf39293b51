#include "coupling/HybridOutput.h"
#include "fem/XdmfFieldSeries.h"

#include <deal.II/base/mpi.h>
#include <deal.II/numerics/data_out.h>

namespace coupling
{
  namespace
  {
    constexpr unsigned int dim = 3;
  } // namespace

  HybridOutput::HybridOutput(const HybridProblem &problem, const std::filesystem::path &directory, const std::string &name)
    : problem_(problem), directory_(directory), name_(name)
  {}

  HybridOutput::~HybridOutput() = default;

  void HybridOutput::write(double time)
  {
    const auto &fem = problem_.fem();
    const auto &weights = problem_.weights();
    const auto &tria = fem.triangulation();

    // FE nodes of the switched-off core show the lattice's displacement.
    std::vector<std::array<double, 3>> core_points;
    std::vector<dealii::types::global_dof_index> core_dofs;
    for (const auto dof : fem.locally_owned_dofs())
      {
        const auto &x = fem.support_point(dof);
        bool inside = true;
        for (int sx = -1; sx <= 1 && inside; sx += 2)
          for (int sy = -1; sy <= 1 && inside; sy += 2)
            for (int sz = -1; sz <= 1 && inside; sz += 2)
              {
                const double e = 1e-6 * weights.cell_size()[0];
                inside = weights.zone({{x[0] + sx * e, x[1] + sy * e, x[2] + sz * e}}) == OverlapWeights::Zone::core;
              }
        if (inside)
          core_dofs.push_back(dof), core_points.push_back({{x[0], x[1], x[2]}});
      }
    // displacement_at is collective with the same points on every rank: gather them.
    std::vector<double> local;
    for (std::size_t i = 0; i < core_points.size(); ++i)
      local.insert(local.end(), {double(core_dofs[i]), core_points[i][0], core_points[i][1], core_points[i][2]});
    const auto all = dealii::Utilities::MPI::all_gather(problem_.communicator(), local);
    std::vector<std::array<double, 3>> points;
    std::vector<double> dof_of_point;
    for (const auto &part : all)
      for (std::size_t i = 0; i < part.size(); i += 4)
        dof_of_point.push_back(part[i]), points.push_back({{part[i + 1], part[i + 2], part[i + 3]}});
    const auto values = problem_.displacement_at(points);
    HybridProblem::VectorType u = fem.solution();
    for (std::size_t i = 0; i < points.size(); ++i)
      {
        const auto dof = static_cast<dealii::types::global_dof_index>(dof_of_point[i]);
        if (u.locally_owned_elements().is_element(dof))
          u(dof) = values[i][fem.dof_component(dof)];
      }
    u.compress(dealii::VectorOperation::insert);
    HybridProblem::VectorType ghosted(fem.locally_owned_dofs(), fem.locally_relevant_dofs(), problem_.communicator());
    ghosted = u;

    dealii::Vector<float> fem_weight(tria.n_active_cells()), zone(tria.n_active_cells()), rank(tria.n_active_cells());
    const float this_rank = float(dealii::Utilities::MPI::this_mpi_process(problem_.communicator()));
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          const auto c = cell->center();
          fem_weight(cell->active_cell_index()) = float(weights.fem_weight({{c[0], c[1], c[2]}}));
          zone(cell->active_cell_index()) = float(int(weights.zone({{c[0], c[1], c[2]}})));
          rank(cell->active_cell_index()) = this_rank;
        }
    dealii::DataOut<dim> data_out;
    data_out.attach_dof_handler(fem.dof_handler());
    const std::vector<std::string> names(dim, "displacement");
    const std::vector<dealii::DataComponentInterpretation::DataComponentInterpretation> kinds(
      dim, dealii::DataComponentInterpretation::component_is_part_of_vector);
    data_out.add_data_vector(ghosted, names, dealii::DataOut<dim>::type_dof_data, kinds);
    data_out.add_data_vector(fem_weight, "fem_weight", dealii::DataOut<dim>::type_cell_data);
    data_out.add_data_vector(zone, "zone", dealii::DataOut<dim>::type_cell_data);
    data_out.add_data_vector(rank, "mpi_rank", dealii::DataOut<dim>::type_cell_data);
    data_out.build_patches(fem.mapping(), fem.fe().degree);
    if (!fem_fields_)
      fem_fields_ = std::make_unique<fem::XdmfFieldSeries>(directory_, name_ + "_fem", problem_.communicator());
    fem_fields_->write(data_out, time); // the mesh in reference coordinates, once
    if (problem_.is_root())
      write_lattice(time);
  }

  void HybridOutput::write_lattice(double time)
  {
    if (!lattice_)
      {
        // Created at the first output, so that a run without field outputs leaves no empty files.
        const dsem::CubicLattice &lattice = problem_.dsem().lattice();
        const std::size_t n = lattice.n_spheres();
        reference_positions_.resize(3 * n);
        std::vector<double> weight(n), radius(n, 0.5 * lattice.spacing());
        std::vector<std::int32_t> tied(n);
        for (std::size_t s = 0; s < n; ++s)
          {
            const auto X = lattice.reference_position(s);
            for (int c = 0; c < 3; ++c)
              reference_positions_[3 * s + c] = X[c];
            weight[s] = problem_.sphere_weights()[s];
            tied[s] = problem_.tie_number(s) >= 0 ? 1 : 0;
          }
        lattice_ = std::make_unique<dsem::XdmfPointWriter>(directory_, name_ + "_dsem");
        lattice_->add_static_field("dsem_weight", dsem::FieldKind::scalar, weight);
        lattice_->add_static_field("tied", tied);
        lattice_->add_static_field("radius", dsem::FieldKind::scalar, radius);
      }
    const dsem::VectorField &u = problem_.dsem_displacement();
    lattice_->begin_step(time, reference_positions_.data(), u.size());
    lattice_->add_field("displacement", dsem::FieldKind::vector, u.interleaved().data());
    lattice_->end_step();
  }
} // namespace coupling
