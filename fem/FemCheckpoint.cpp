#include "fem/FemCheckpoint.h"

#include "dsem/base/InputError.h"
#include "dsem/base/NumberText.h"
#include "dsem/io/CheckpointFile.h"
#include "dsem/model/Analysis.h"

#include <deal.II/base/mpi.h>

#include <cmath>
#include <sstream>

namespace fem
{
  using dsem::CheckpointFile;

  namespace
  {
    constexpr const char *format_name = "dsemfem FEM checkpoint 1";
    constexpr const char *explicit_format_name = "dsemfem FEM explicit checkpoint 1";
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

  void FemCheckpoint::write_problem(CheckpointFile &f, const SolidMechanicsProblem &p)
  {
    f.write("solution", owned_values(p.solution()));
    f.write("residual", owned_values(p.residual()));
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
  }

  void FemCheckpoint::read_problem(const CheckpointFile &f, const SolidMechanicsProblem &p, Content &c)
  {
    const std::size_t n = p.locally_owned_dofs().n_elements();
    c.solution = f.read_doubles("solution", n);
    c.residual = f.read_doubles("residual", n);
    std::size_t n_points = 0;
    for (const auto &cell : p.dof_handler().active_cell_iterators())
      if (cell->is_locally_owned())
        n_points += p.quadrature_point_data(cell).size();
    c.point_history = f.read_doubles("point_history", values_per_point * n_points);
  }

  void FemCheckpoint::restore_problem(const Content &c, SolidMechanicsProblem &p)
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
    require_one_rank(p, file.string());
    CheckpointFile f = CheckpointFile::create(file, format_name, fingerprint(p));
    const StaticSolver::History h = solver.history();
    f.write("scalars", std::vector<double>{p.time(), double(step), p.plastic_dissipation(), h.external_work,
                                           double(h.total_iterations), double(h.total_cutbacks)});
    write_problem(f, p);
    f.write("previous_internal_force", h.previous_internal_force);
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
    read_problem(f, p, c);
    c.solver.previous_internal_force = f.read_doubles("previous_internal_force");
    if (!c.solver.previous_internal_force.empty() && c.solver.previous_internal_force.size() != c.solution.size())
      f.refuse("a consistent dsemfem checkpoint (previous_internal_force has the wrong size)");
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
    require_one_rank(p, file.string());
    CheckpointFile f = CheckpointFile::create(file, explicit_format_name, explicit_fingerprint(p, dynamics.time_step()));
    const ExplicitDynamics::State s = dynamics.state();
    const ExplicitDynamics::Energies &e = s.energies;
    f.write("scalars", std::vector<double>{p.time(), double(s.n_steps), p.plastic_dissipation(), dynamics.time_step()});
    f.write("energies", std::vector<double>{e.kinetic, e.internal, e.external_work, e.reaction_work, e.damping_work,
                                            e.initial, e.peak});
    write_problem(f, p);
    for (const auto &[name, values] : {std::pair{dynamics_vectors[0], &s.velocity},
                                       std::pair{dynamics_vectors[1], &s.acceleration},
                                       std::pair{dynamics_vectors[2], &s.internal_force},
                                       std::pair{dynamics_vectors[3], &s.external_force}})
      f.write(name, *values);
    f.write("run", run);
    f.commit();
  }

  FemCheckpoint::Content FemCheckpoint::read_explicit(const std::filesystem::path &file, const SolidMechanicsProblem &p,
                                                      double time_step)
  {
    require_one_rank(p, file.string());
    const CheckpointFile f = CheckpointFile::open(file, explicit_format_name, explicit_fingerprint(p, time_step));
    Content c;
    const std::vector<double> scalars = f.read_doubles("scalars", 4);
    const std::vector<double> energies = f.read_doubles("energies", 7);
    c.time = scalars[0];
    c.step = static_cast<std::size_t>(scalars[1]);
    c.plastic_dissipation = scalars[2];
    c.time_step = scalars[3];
    ExplicitDynamics::State &s = c.dynamics;
    s.n_steps = c.step;
    ExplicitDynamics::Energies &e = s.energies;
    e.kinetic = energies[0], e.internal = energies[1], e.external_work = energies[2], e.reaction_work = energies[3];
    e.damping_work = energies[4], e.initial = energies[5], e.peak = energies[6];
    read_problem(f, p, c);
    const std::size_t n = c.solution.size();
    s.velocity = f.read_doubles(dynamics_vectors[0], n);
    s.acceleration = f.read_doubles(dynamics_vectors[1], n);
    s.internal_force = f.read_doubles(dynamics_vectors[2], n);
    s.external_force = f.read_doubles(dynamics_vectors[3], n);
    c.run = f.read_doubles("run");
    return c;
  }

  void FemCheckpoint::restore(const Content &c, SolidMechanicsProblem &p, ExplicitDynamics &dynamics)
  {
    restore_problem(c, p);
    dynamics.restore(c.dynamics);
  }
} // namespace fem
