#include "coupling/HybridOutput.h"

#include "dsem/io/AtomicFile.h"

#include <deal.II/base/mpi.h>
#include <deal.II/numerics/data_out.h>

#include <fstream>
#include <iomanip>
#include <sstream>

namespace coupling
{
  namespace
  {
    constexpr unsigned int dim = 3;

    std::string number(unsigned int n)
    {
      std::ostringstream s;
      s << std::setw(4) << std::setfill('0') << n;
      return s.str();
    }
  } // namespace

  HybridOutput::HybridOutput(const HybridProblem &problem, const std::filesystem::path &directory, const std::string &name)
    : problem_(problem), directory_(directory), name_(name)
  {}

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
    const std::string fem_file = data_out.write_vtu_with_pvtu_record(directory_.string() + "/", name_ + "_fem",
                                                                     n_outputs_, problem_.communicator(), 4);
    const std::string dsem_file = name_ + "_dsem_" + number(n_outputs_) + ".vtu";
    if (problem_.is_root())
      {
        write_lattice(directory_ / dsem_file);
        entries_.push_back({time, {{fem_file, dsem_file}}});
        std::ostringstream pvd;
        pvd << "<?xml version=\"1.0\"?>\n"
            << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
        pvd.precision(12);
        for (const auto &e : entries_)
          for (int part = 0; part < 2; ++part)
            pvd << "    <DataSet timestep=\"" << e.first << "\" group=\"\" part=\"" << part << "\" name=\""
                << (part == 0 ? "fem" : "dsem") << "\" file=\"" << e.second[part] << "\"/>\n";
        pvd << "  </Collection>\n</VTKFile>\n";
        dsem::AtomicFile::write(directory_ / collection_file(), pvd.str());
      }
    ++n_outputs_;
  }

  void HybridOutput::write_lattice(const std::filesystem::path &file) const
  {
    const dsem::DsemSystem &dsem = problem_.dsem();
    const dsem::CubicLattice &lat = dsem.lattice();
    const dsem::VectorField &u = problem_.dsem_displacement();
    const std::size_t n = lat.n_spheres();
    const double L = lat.spacing();
    std::ostringstream s;
    s.precision(17);
    s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
      << "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      {
        const auto x = lat.reference_position(i);
        s << x[0] << ' ' << x[1] << ' ' << x[2] << '\n';
      }
    s << "        </DataArray>\n      </Points>\n      <Cells>\n"
      << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << i << '\n';
    s << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << i + 1 << '\n';
    s << "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << "1\n"; // VTK_VERTEX
    s << "        </DataArray>\n      </Cells>\n      <PointData Vectors=\"displacement\" Scalars=\"dsem_weight\">\n"
      << "        <DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << u.x[i] << ' ' << u.y[i] << ' ' << u.z[i] << '\n';
    s << "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"dsem_weight\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << problem_.sphere_weights()[i] << '\n';
    s << "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"tied\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << (problem_.tie_number(i) >= 0 ? 1 : 0) << '\n';
    s << "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << 0.5 * L << '\n';
    s << "        </DataArray>\n      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    dsem::AtomicFile::write(file, s.str());
  }
} // namespace coupling
