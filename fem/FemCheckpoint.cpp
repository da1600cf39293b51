#include "fem/FemCheckpoint.h"

#include "dsem/base/InputError.h"
#include "dsem/io/CheckpointFile.h"

#include <deal.II/base/mpi.h>

#include <sstream>

namespace fem
{
  using dsem::CheckpointFile;

  namespace
  {
    constexpr const char *format_name = "dsemfem FEM checkpoint 1";
    constexpr unsigned int values_per_point = 13; // eps_p (6), alpha, sigma (6)

    std::vector<double> owned_values(const SolidMechanicsProblem::VectorType &v)
    {
      std::vector<double> out;
      for (const auto i : v.locally_owned_elements())
        out.push_back(v(i));
      return out;
    }

    void set_owned_values(SolidMechanicsProblem::VectorType &v, const std::vector<double> &values)
    {
      std::size_t k = 0;
      for (const auto i : v.locally_owned_elements())
        v(i) = values[k++];
      v.compress(dealii::VectorOperation::insert);
    }

    void require_one_rank(const SolidMechanicsProblem &problem, const std::string &file)
    {
      const unsigned int ranks = dealii::Utilities::MPI::n_mpi_processes(problem.mpi_communicator());
      if (ranks != 1)
        throw dsem::InputError("--restart", file, "a run on one MPI rank (FEM checkpoints are written and read on one "
                                                  "rank in this version; this run has " +
                                                    std::to_string(ranks) + ")");
    }
  } // namespace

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
      << " sigma_y " << m.material.yield_stress << " H " << m.material.hardening_modulus << "; constraints "
      << m.constraints.size() << " pressures " << m.loads.pressures.size() << " forces " << m.loads.forces.size();
    for (const auto &c : m.constraints)
      f << " [" << c.region.text << "]";
    return f.str();
  }

  void FemCheckpoint::write(const std::filesystem::path &file, const SolidMechanicsProblem &p, const StaticSolver &solver,
                            std::size_t step)
  {
    require_one_rank(p, file.string());
    CheckpointFile f = CheckpointFile::create(file, format_name, fingerprint(p));
    const StaticSolver::History h = solver.history();
    f.write("scalars", std::vector<double>{p.time(), double(step), p.plastic_dissipation(), h.external_work,
                                           double(h.total_iterations), double(h.total_cutbacks)});
    f.write("solution", owned_values(p.solution()));
    f.write("residual", owned_values(p.residual()));
    f.write("previous_internal_force", h.previous_internal_force);
    std::vector<double> history;
    for (const auto &cell : p.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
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
    f.write("point_history", history);
    f.commit();
  }

  FemCheckpoint::Content FemCheckpoint::read(const std::filesystem::path &file, const SolidMechanicsProblem &p)
  {
    require_one_rank(p, file.string());
    const CheckpointFile f = CheckpointFile::open(file, format_name, fingerprint(p));
    Content c;
    const std::vector<double> scalars = f.read_doubles("scalars", 6);
    c.time = scalars[0];
    c.step = static_cast<std::size_t>(scalars[1]);
    c.plastic_dissipation = scalars[2];
    c.solver.external_work = scalars[3];
    c.solver.total_iterations = static_cast<unsigned int>(scalars[4]);
    c.solver.total_cutbacks = static_cast<unsigned int>(scalars[5]);
    const std::size_t n = p.locally_owned_dofs().n_elements();
    c.solution = f.read_doubles("solution", n);
    c.residual = f.read_doubles("residual", n);
    c.solver.previous_internal_force = f.read_doubles("previous_internal_force");
    if (!c.solver.previous_internal_force.empty() && c.solver.previous_internal_force.size() != n)
      f.refuse("a consistent dsemfem checkpoint (previous_internal_force has the wrong size)");
    std::size_t n_points = 0;
    for (const auto &cell : p.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
        n_points += p.quadrature_point_data(cell).size();
    c.point_history = f.read_doubles("point_history", values_per_point * n_points);
    return c;
  }

  void FemCheckpoint::restore(const Content &c, SolidMechanicsProblem &p, StaticSolver &solver)
  {
    SolidMechanicsProblem::VectorType u = p.solution(), r = p.residual();
    set_owned_values(u, c.solution);
    set_owned_values(r, c.residual);
    p.set_solution(u);
    p.set_residual(r);
    p.set_time(c.time);
    p.set_plastic_dissipation(c.plastic_dissipation);
    std::size_t k = 0;
    for (const auto &cell : p.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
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
    solver.restore(c.solver);
  }
} // namespace fem
