#include "fem/FemCheckpoint.h"

#include "dsem/base/InputError.h"
#include "dsem/base/NumberText.h"
#include "dsem/io/CheckpointFile.h"
#include "dsem/model/Analysis.h"

#include <deal.II/base/mpi.h>
#include <deal.II/grid/cell_id.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>

namespace fem
{
  using dsem::CheckpointFile;

  namespace
  {
    constexpr const char *format_name = "dsemfem FEM checkpoint 2";
    constexpr const char *explicit_format_name = "dsemfem FEM explicit checkpoint 2";
    constexpr unsigned int values_per_point = 13; // eps_p (6), alpha, sigma (6)
    using VectorType = SolidMechanicsProblem::VectorType;
    using CellKey = std::array<unsigned int, 4>; // CellId::to_binary<3>()

    bool is_root(const SolidMechanicsProblem &p) { return dealii::Utilities::MPI::this_mpi_process(p.mpi_communicator()) == 0; }

    void set_owned_values(VectorType &v, const std::vector<double> &values)
    {
      std::size_t k = 0;
      for (const auto i : v.locally_owned_elements())
        v(i) = values[k++];
      v.compress(dealii::VectorOperation::insert);
    }

    std::vector<SolidMechanicsProblem::CellIterator> owned_cells(const SolidMechanicsProblem &p)
    {
      std::vector<SolidMechanicsProblem::CellIterator> cells;
      for (const auto &cell : p.dof_handler().active_cell_iterators())
        if (cell->is_locally_owned())
          cells.push_back(cell);
      return cells;
    }

    // Everything on every rank, concatenated in rank order on root (empty elsewhere).
    std::vector<double> gather_on_root(const std::vector<double> &local, MPI_Comm comm)
    {
      const unsigned int n_ranks = dealii::Utilities::MPI::n_mpi_processes(comm);
      const bool root = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
      int n = static_cast<int>(local.size());
      std::vector<int> counts(root ? n_ranks : 0), offsets(root ? n_ranks : 0);
      MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm);
      std::vector<double> all;
      if (root)
        {
          std::partial_sum(counts.begin(), counts.end() - 1, offsets.begin() + 1);
          all.resize(offsets.back() + counts.back());
        }
      MPI_Gatherv(local.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0, comm);
      return all;
    }

    void broadcast(std::vector<double> &v, MPI_Comm comm)
    {
      unsigned long n = v.size();
      MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG, 0, comm);
      v.resize(n);
      MPI_Bcast(v.data(), static_cast<int>(n), MPI_DOUBLE, 0, comm);
    }

    // The FE state is stored cell by cell, in the order of the cells' CellIds, so that a
    // checkpoint does not depend on the number of ranks or the DoF numbering: per cell its id
    // (4 numbers), the values of each vector at the cell's DoFs, the point history.
    class CellLayout
    {
    public:
      explicit CellLayout(const SolidMechanicsProblem &p)
        : problem_(p), cells_(owned_cells(p)), dofs_per_cell_(p.fe().n_dofs_per_cell())
      {
        std::vector<double> ids;
        for (const auto &cell : cells_)
          for (const unsigned int i : cell->id().template to_binary<3>())
            ids.push_back(i);
        ids_ = gather_on_root(ids, p.mpi_communicator());
        const std::size_t n = ids_.size() / 4;
        order_.resize(n);
        std::iota(order_.begin(), order_.end(), 0);
        std::sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
          return std::lexicographical_compare(ids_.begin() + 4 * a, ids_.begin() + 4 * a + 4, ids_.begin() + 4 * b,
                                              ids_.begin() + 4 * b + 4);
        });
      }

      // Root: the ids in storage order.
      std::vector<double> sorted_ids() const { return sorted(ids_, 4); }

      // Collective: an owned vector as values per cell DoF, in storage order on root.
      std::vector<double> cell_values(const VectorType &owned) const
      {
        VectorType ghosted(problem_.locally_owned_dofs(), problem_.locally_relevant_dofs(), problem_.mpi_communicator());
        ghosted = owned;
        std::vector<double> local;
        std::vector<dealii::types::global_dof_index> dofs(dofs_per_cell_);
        for (const auto &cell : cells_)
          {
            cell->get_dof_indices(dofs);
            for (const auto d : dofs)
              local.push_back(ghosted(d));
          }
        return sorted(gather_on_root(local, problem_.mpi_communicator()), dofs_per_cell_);
      }

      std::vector<double> cell_values(const std::vector<double> &owned) const
      {
        VectorType v(problem_.locally_owned_dofs(), problem_.mpi_communicator());
        if (!owned.empty())
          set_owned_values(v, owned);
        return cell_values(v);
      }

      // Collective: per-cell blocks of `width` values in storage order on root.
      std::vector<double> cell_blocks(const std::vector<double> &local, std::size_t width) const
      {
        return sorted(gather_on_root(local, problem_.mpi_communicator()), width);
      }

      const std::vector<SolidMechanicsProblem::CellIterator> &cells() const { return cells_; }
      unsigned int dofs_per_cell() const { return dofs_per_cell_; }

    private:
      std::vector<double> sorted(const std::vector<double> &v, std::size_t width) const
      {
        std::vector<double> out;
        out.reserve(v.size());
        for (const std::size_t c : order_)
          out.insert(out.end(), v.begin() + width * c, v.begin() + width * (c + 1));
        return out;
      }

      const SolidMechanicsProblem &problem_;
      std::vector<SolidMechanicsProblem::CellIterator> cells_;
      unsigned int dofs_per_cell_;
      std::vector<double> ids_;       // root: gathered, in rank order
      std::vector<std::size_t> order_; // root: storage position -> gathered cell
    };

    // Reading: every rank finds its cells in the stored (broadcast) ids.
    class StoredCells
    {
    public:
      StoredCells(const std::vector<double> &ids, const SolidMechanicsProblem &p, const std::string &file)
        : cells_(owned_cells(p))
      {
        std::map<CellKey, std::size_t> position;
        for (std::size_t c = 0; 4 * c + 3 < ids.size(); ++c)
          position[{{unsigned(ids[4 * c]), unsigned(ids[4 * c + 1]), unsigned(ids[4 * c + 2]), unsigned(ids[4 * c + 3])}}] = c;
        int found = 1;
        for (const auto &cell : cells_)
          {
            const auto it = position.find(cell->id().template to_binary<3>());
            if (it == position.end())
              found = 0;
            else
              index_.push_back(it->second);
          }
        MPI_Allreduce(MPI_IN_PLACE, &found, 1, MPI_INT, MPI_MIN, p.mpi_communicator());
        if (!found)
          throw dsem::InputError("--restart", file, "a checkpoint of this mesh (a cell of the mesh is not in it)");
      }

      // The owned entries of a vector from its per-cell-DoF values.
      std::vector<double> owned_values(const SolidMechanicsProblem &p, const std::vector<double> &values) const
      {
        const unsigned int n = p.fe().n_dofs_per_cell();
        const dealii::IndexSet &owned = p.locally_owned_dofs();
        std::vector<double> out(owned.n_elements(), 0.0);
        std::vector<dealii::types::global_dof_index> dofs(n);
        for (std::size_t k = 0; k < cells_.size(); ++k)
          {
            cells_[k]->get_dof_indices(dofs);
            for (unsigned int i = 0; i < n; ++i)
              if (owned.is_element(dofs[i]))
                out[owned.index_within_set(dofs[i])] = values[n * index_[k] + i];
          }
        return out;
      }

      // This rank's per-cell blocks of `width` values, in its cell order.
      std::vector<double> local_blocks(const std::vector<double> &values, std::size_t width) const
      {
        std::vector<double> out;
        for (const std::size_t c : index_)
          out.insert(out.end(), values.begin() + width * c, values.begin() + width * (c + 1));
        return out;
      }

    private:
      std::vector<SolidMechanicsProblem::CellIterator> cells_;
      std::vector<std::size_t> index_; // owned cell -> stored position
    };

    std::vector<double> read_everywhere(const CheckpointFile *f, const std::string &name, std::size_t n, MPI_Comm comm)
    {
      std::vector<double> v;
      FemCheckpoint::on_root(comm, [&]() { v = n > 0 ? f->read_doubles(name, n) : f->read_doubles(name); });
      broadcast(v, comm);
      return v;
    }

    std::string explicit_fingerprint(const SolidMechanicsProblem &p, double time_step)
    {
      std::ostringstream f;
      f.precision(17);
      f << FemCheckpoint::fingerprint(p) << "; rho " << p.model().material.density << " Rayleigh "
        << p.settings().rayleigh_alpha << " " << p.settings().rayleigh_beta << " time step " << time_step;
      return f.str();
    }

    const char *const dynamics_vectors[4] = {"velocity", "acceleration", "internal_force", "external_force"};
  } // namespace

  void FemCheckpoint::on_root(MPI_Comm comm, const std::function<void()> &work)
  {
    std::string error[3];
    if (dealii::Utilities::MPI::this_mpi_process(comm) == 0)
      try
        {
          work();
        }
      catch (const dsem::InputError &e)
        {
          error[0] = e.parameter(), error[1] = e.value(), error[2] = e.allowed();
        }
    for (std::string &text : error)
      text = dealii::Utilities::MPI::broadcast(comm, text, 0);
    if (!error[0].empty())
      throw dsem::InputError(error[0], error[1], error[2]);
  }

  std::unique_ptr<CheckpointFile> FemCheckpoint::open(const std::filesystem::path &file, const std::string &format,
                                                      const std::string &fingerprint, MPI_Comm comm)
  {
    std::unique_ptr<CheckpointFile> f;
    on_root(comm, [&]() { f = std::make_unique<CheckpointFile>(CheckpointFile::open(file, format, fingerprint)); });
    return f;
  }

  std::string FemCheckpoint::fingerprint(const SolidMechanicsProblem &p)
  {
    const dsem::Model &m = p.model();
    const FemSettings &s = p.settings();
    std::ostringstream f;
    f.precision(17);
    f << "Q" << s.degree << (s.b_bar ? " B-bar" : "") << " cells " << p.triangulation().n_global_active_cells()
      << " dofs " << p.n_dofs() << " mesh " << s.subdivisions[0] << "x" << s.subdivisions[1] << "x" << s.subdivisions[2]
      << " refinements " << s.n_global_refinements << " file '" << s.mesh_file << "' distortion " << s.mesh_distortion
      << "; size " << m.geometry.size[0] << " " << m.geometry.size[1] << " " << m.geometry.size[2] << "; E "
      << m.material.young_modulus << " nu " << m.material.poisson_ratio << " plasticity " << int(m.material.plasticity)
      << " sigma_y " << m.material.yield_stress << " H " << m.material.hardening_modulus
      << (m.material.saturation_stress > 0 ? " saturation " + std::to_string(m.material.saturation_stress) : std::string())
      << "; constraints "
      << m.constraints.size() << " pressures " << m.loads.pressures.size() << " forces " << m.loads.forces.size();
    for (const auto &c : m.constraints)
      f << " [" << c.region.text << "]";
    return f.str();
  }

  void FemCheckpoint::write_problem(CheckpointFile *f, const SolidMechanicsProblem &p)
  {
    const CellLayout layout(p);
    std::vector<double> history;
    for (const auto &cell : layout.cells())
      for (const auto &q : p.quadrature_point_data(cell))
        {
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = i; j < 3; ++j)
              history.push_back(q->committed.plastic_strain[i][j]);
          history.push_back(q->committed.equivalent_plastic_strain);
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = i; j < 3; ++j)
              history.push_back(q->committed_stress[i][j]);
        }
    const std::size_t width = values_per_point * p.quadrature().size();
    const std::vector<double> ids = layout.sorted_ids(), solution = layout.cell_values(p.solution()),
                              residual = layout.cell_values(p.residual()), points = layout.cell_blocks(history, width);
    if (!f)
      return;
    f->write("cells", ids);
    f->write("solution", solution);
    f->write("residual", residual);
    f->write("point_history", points);
  }

  void FemCheckpoint::write_owned(CheckpointFile *f, const SolidMechanicsProblem &p, const std::string &name,
                                  const std::vector<double> &owned)
  {
    const std::vector<double> values = CellLayout(p).cell_values(owned);
    if (f)
      f->write(name, values);
  }

  void FemCheckpoint::read_problem(const CheckpointFile *f, const SolidMechanicsProblem &p, Content &c)
  {
    const MPI_Comm comm = p.mpi_communicator();
    const std::size_t n_cells = p.triangulation().n_global_active_cells();
    const std::size_t n_values = n_cells * p.fe().n_dofs_per_cell();
    const std::size_t width = values_per_point * p.quadrature().size();
    const StoredCells cells(read_everywhere(f, "cells", 4 * n_cells, comm), p, f ? f->path().string() : std::string());
    c.solution = cells.owned_values(p, read_everywhere(f, "solution", n_values, comm));
    c.residual = cells.owned_values(p, read_everywhere(f, "residual", n_values, comm));
    c.point_history = cells.local_blocks(read_everywhere(f, "point_history", width * n_cells, comm), width);
  }

  std::vector<double> FemCheckpoint::read_owned(const CheckpointFile *f, const SolidMechanicsProblem &p,
                                                const std::string &name)
  {
    const MPI_Comm comm = p.mpi_communicator();
    const std::size_t n_cells = p.triangulation().n_global_active_cells();
    const StoredCells cells(read_everywhere(f, "cells", 4 * n_cells, comm), p, f ? f->path().string() : std::string());
    return cells.owned_values(p, read_everywhere(f, name, n_cells * p.fe().n_dofs_per_cell(), comm));
  }

  std::vector<double> FemCheckpoint::read_scalars(const CheckpointFile *f, const SolidMechanicsProblem &p,
                                                  const std::string &name, std::size_t n)
  {
    return read_everywhere(f, name, n, p.mpi_communicator());
  }

  void FemCheckpoint::restore_problem(const Content &c, SolidMechanicsProblem &p)
  {
    VectorType u = p.solution(), r = p.residual();
    set_owned_values(u, c.solution);
    set_owned_values(r, c.residual);
    p.set_solution(u);
    p.set_residual(r);
    p.set_time(c.time);
    p.set_plastic_dissipation(c.plastic_dissipation);
    std::size_t k = 0;
    for (const auto &cell : owned_cells(p))
      for (const auto &q : p.quadrature_point_data(cell))
        {
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = i; j < 3; ++j)
              q->committed.plastic_strain[i][j] = c.point_history[k++];
          q->committed.equivalent_plastic_strain = c.point_history[k++];
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = i; j < 3; ++j)
              q->committed_stress[i][j] = c.point_history[k++];
          q->trial = q->committed;
          q->trial_stress = q->committed_stress;
          q->trial_plastic_work = 0;
        }
  }

  std::size_t FemCheckpoint::load_step_at(double t, const dsem::Analysis &analysis, const std::string &file)
  {
    const double dt = analysis.end_time / double(analysis.n_load_steps);
    const double k = std::round(t / dt);
    if (std::abs(k * dt - t) > 1e-12 * analysis.end_time || k < 1 || k >= double(analysis.n_load_steps))
      throw dsem::InputError("--restart", file,
                             "a checkpoint at one of this scene's load steps before its end (it is at t = " +
                               dsem::number_text(t, 6) + "; the steps are multiples of " + dsem::number_text(dt, 6) +
                               " up to " + dsem::number_text(analysis.end_time, 6) + ")");
    return static_cast<std::size_t>(k);
  }

  void FemCheckpoint::write(const std::filesystem::path &file, const SolidMechanicsProblem &p, const StaticSolver &solver,
                            std::size_t step)
  {
    std::unique_ptr<CheckpointFile> f;
    if (is_root(p))
      f = std::make_unique<CheckpointFile>(CheckpointFile::create(file, format_name, fingerprint(p)));
    const StaticSolver::History h = solver.history();
    write_problem(f.get(), p);
    write_owned(f.get(), p, "previous_internal_force", h.previous_internal_force);
    if (!f)
      return;
    f->write("scalars", std::vector<double>{p.time(), double(step), p.plastic_dissipation(), h.external_work,
                                            double(h.total_iterations), double(h.total_cutbacks)});
    f->commit();
  }

  FemCheckpoint::Content FemCheckpoint::read(const std::filesystem::path &file, const SolidMechanicsProblem &p)
  {
    const std::unique_ptr<CheckpointFile> f = open(file, format_name, fingerprint(p), p.mpi_communicator());
    Content c;
    const std::vector<double> scalars = read_scalars(f.get(), p, "scalars", 6);
    c.time = scalars[0];
    c.step = static_cast<std::size_t>(scalars[1]);
    c.plastic_dissipation = scalars[2];
    c.solver.external_work = scalars[3];
    c.solver.total_iterations = static_cast<unsigned int>(scalars[4]);
    c.solver.total_cutbacks = static_cast<unsigned int>(scalars[5]);
    read_problem(f.get(), p, c);
    c.solver.previous_internal_force = read_owned(f.get(), p, "previous_internal_force");
    return c;
  }

  void FemCheckpoint::restore(const Content &c, SolidMechanicsProblem &p, StaticSolver &solver)
  {
    restore_problem(c, p);
    solver.restore(c.solver);
  }

  void FemCheckpoint::write(const std::filesystem::path &file, const SolidMechanicsProblem &p,
                            const ExplicitDynamics &dynamics, const std::vector<double> &run)
  {
    std::unique_ptr<CheckpointFile> f;
    if (is_root(p))
      f = std::make_unique<CheckpointFile>(
        CheckpointFile::create(file, explicit_format_name, explicit_fingerprint(p, dynamics.time_step())));
    const ExplicitDynamics::State s = dynamics.state();
    write_problem(f.get(), p);
    for (const auto &[name, values] : {std::pair{dynamics_vectors[0], &s.velocity},
                                       std::pair{dynamics_vectors[1], &s.acceleration},
                                       std::pair{dynamics_vectors[2], &s.internal_force},
                                       std::pair{dynamics_vectors[3], &s.external_force}})
      write_owned(f.get(), p, name, *values);
    if (!f)
      return;
    const ExplicitDynamics::Energies &e = s.energies;
    f->write("scalars", std::vector<double>{p.time(), double(s.n_steps), p.plastic_dissipation(), dynamics.time_step()});
    f->write("energies", std::vector<double>{e.kinetic, e.internal, e.external_work, e.reaction_work, e.damping_work,
                                             e.initial, e.peak});
    f->write("run", run);
    f->commit();
  }

  FemCheckpoint::Content FemCheckpoint::read_explicit(const std::filesystem::path &file, const SolidMechanicsProblem &p,
                                                      double time_step)
  {
    const std::unique_ptr<CheckpointFile> f =
      open(file, explicit_format_name, explicit_fingerprint(p, time_step), p.mpi_communicator());
    Content c;
    const std::vector<double> scalars = read_scalars(f.get(), p, "scalars", 4);
    const std::vector<double> energies = read_scalars(f.get(), p, "energies", 7);
    c.time = scalars[0];
    c.step = static_cast<std::size_t>(scalars[1]);
    c.plastic_dissipation = scalars[2];
    c.time_step = scalars[3];
    ExplicitDynamics::State &s = c.dynamics;
    s.n_steps = c.step;
    ExplicitDynamics::Energies &e = s.energies;
    e.kinetic = energies[0], e.internal = energies[1], e.external_work = energies[2], e.reaction_work = energies[3];
    e.damping_work = energies[4], e.initial = energies[5], e.peak = energies[6];
    read_problem(f.get(), p, c);
    s.velocity = read_owned(f.get(), p, dynamics_vectors[0]);
    s.acceleration = read_owned(f.get(), p, dynamics_vectors[1]);
    s.internal_force = read_owned(f.get(), p, dynamics_vectors[2]);
    s.external_force = read_owned(f.get(), p, dynamics_vectors[3]);
    c.run = read_scalars(f.get(), p, "run", 0);
    return c;
  }

  void FemCheckpoint::restore(const Content &c, SolidMechanicsProblem &p, ExplicitDynamics &dynamics)
  {
    restore_problem(c, p);
    dynamics.restore(c.dynamics);
  }
} // namespace fem
