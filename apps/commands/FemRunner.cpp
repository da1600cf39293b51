#include "apps/commands/FemRunner.h"
#include "dsem/base/NumberText.h"

#include "apps/scene/FemSection.h"
#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"
#include "dsem/base/RunFailure.h"
#include "dsem/io/CheckpointRotation.h"
#include "dsem/io/CsvWriter.h"
#include "dsem/io/ProgressLine.h"
#include "fem/ExplicitDynamics.h"
#include "fem/FemCheckpoint.h"
#include "fem/FemPostProcessor.h"
#include "fem/FiniteStrainOnset.h"
#include "fem/LinearBuckling.h"
#include "fem/SolidMechanicsProblem.h"
#include "fem/StaticSolver.h"

#include <deal.II/base/mpi.h>

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dsemfem
{
  using dealii::Point;
  using Clock = std::chrono::steady_clock;

  namespace
  {
    double seconds_since(Clock::time_point start)
    {
      return std::chrono::duration<double>(Clock::now() - start).count();
    }


    std::vector<Point<3>> line_points(const fem::FemSettings::SampleLine &line)
    {
      std::vector<Point<3>> points;
      for (unsigned int i = 0; i < line.n_points; ++i)
        {
          const double s = double(i) / (line.n_points - 1);
          points.emplace_back(line.start[0] + s * (line.end[0] - line.start[0]),
                              line.start[1] + s * (line.end[1] - line.start[1]),
                              line.start[2] + s * (line.end[2] - line.start[2]));
        }
      return points;
    }

    std::string format(double v) { return dsem::number_text(v, 6); }
  } // namespace

  void FemRunner::limit_blas_threads()
  {
    if (std::getenv("OPENBLAS_NUM_THREADS") || std::getenv("OMP_NUM_THREADS"))
      return;
    using SetThreads = void (*)(int);
    if (void *symbol = dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))
      reinterpret_cast<SetThreads>(symbol)(1);
  }

  std::unique_ptr<SceneRunner> FemRunner::make(const Scene &scene)
  {
    try
      {
        const fem::FemSettings settings = FemSection::parse(scene.prm(), scene.file_name());
        return std::unique_ptr<SceneRunner>(new FemRunner(scene, settings));
      }
    catch (const dsem::InputError &e)
      {
        throw e.source().empty() ? e.with_source("scene '" + scene.file_name() + "'") : e;
      }
  }

  FemRunner::FemRunner(const Scene &scene, const fem::FemSettings &settings)
    : settings_(settings)
  {
    const auto start = Clock::now();
    limit_blas_threads();
    const dsem::Model &model = scene.model();
    is_root_ = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    problem_ = std::make_unique<fem::SolidMechanicsProblem>(model, settings_, MPI_COMM_WORLD);
    problem_->setup();
    post_ = std::make_unique<fem::FemPostProcessor>(*problem_);

    for (const auto &line : settings_.sample_lines)
      {
        line_ids_.push_back(post_->register_points(line_points(line)));
        if (!post_->all_points_found(line_ids_.back()))
          throw dsem::InputError("FEM/sample lines", line.name, "lines whose points all lie inside the body");
      }
    for (const auto &section : settings_.sections)
      {
        const std::string problem_text = post_->check_section(section.axis, section.position);
        if (!problem_text.empty())
          throw dsem::InputError("FEM/sections", section.name + " : " + std::string(1, char('x' + section.axis)) +
                                                   " = " + format(section.position),
                                 "a plane through the body, parallel to cell faces (" + problem_text + ")");
        nodal_sections_.push_back(post_->plane_on_cell_faces(section.axis, section.position));
      }

    if (settings_.buckling.enabled)
      {
        if (model.analysis.type == dsem::Analysis::Type::dynamic)
          throw dsem::InputError("Analysis/type", "dynamic", "static with Buckling/enabled = true");
        buckling_ = std::make_unique<fem::LinearBuckling>(*problem_, settings_.buckling);
        if (settings_.buckling.finite_strain_onset)
          onset_ = std::make_unique<fem::FiniteStrainOnset>(*problem_); // refuses loads and MPI here
      }
    if (model.analysis.type == dsem::Analysis::Type::dynamic)
      {
        critical_time_step_ = problem_->critical_time_step();
        const double requested = model.analysis.time_step;
        if (requested > critical_time_step_)
          throw dsem::InputError("Analysis/time step", format(requested),
                                 "0 (automatic) or a step in (0, " + format(critical_time_step_) +
                                   "] s, the central-difference stability limit of this mesh");
        const double dt = requested > 0 ? requested : model.analysis.time_step_safety * critical_time_step_;
        const double n_steps = std::ceil(model.analysis.end_time / dt - 1e-9);
        if (n_steps > 2e9)
          throw dsem::InputError("Analysis/end time", format(model.analysis.end_time),
                                 "at most 2e9 explicit steps of " + format(dt) + " s");
        time_step_ = model.analysis.end_time / n_steps;
      }
    setup_seconds_ = seconds_since(start);
  }

  struct FemRunner::Restart
  {
    fem::FemCheckpoint::Content content;
    std::size_t step = 0; // the load step of this scene the checkpoint is at
    std::string file;
  };

  FemRunner::~FemRunner() = default;

  void FemRunner::restart_from(const std::string &checkpoint)
  {
    const dsem::Analysis &analysis = problem_->model().analysis;
    if (buckling_)
      throw dsem::InputError("--restart", checkpoint, "a scene without Buckling/enabled (a buckling analysis is one solve)");
    auto restart = std::make_unique<Restart>();
    restart->file = checkpoint;
    if (analysis.type == dsem::Analysis::Type::dynamic)
      {
        restart->content = fem::FemCheckpoint::read_explicit(checkpoint, *problem_, time_step_);
        const auto n = static_cast<std::size_t>(std::llround(analysis.end_time / time_step_));
        if (restart->content.step >= n)
          throw dsem::InputError("--restart", checkpoint,
                                 "a checkpoint before the scene's end time " + format(analysis.end_time) +
                                   " s (it is at step " + std::to_string(restart->content.step) + " of " +
                                   std::to_string(n) + ", t = " + format(restart->content.time) + " s)");
        restart->step = restart->content.step;
      }
    else
      {
        restart->content = fem::FemCheckpoint::read(checkpoint, *problem_);
        restart->step = fem::FemCheckpoint::load_step_at(restart->content.time, analysis, checkpoint);
      }
    restart_ = std::move(restart);
  }

  void FemRunner::open_outputs(dsem::RunFolder &folder, bool dynamic)
  {
    if (!is_root_)
      return;
    const dsem::OutputSettings &out = problem_->model().output;
    std::vector<std::string> columns{"step", "time", "kinetic", "strain", "external_work", "dissipated", "balance_error"};
    for (const auto &p : out.probes)
      for (const char *c : {"ux", "uy", "uz"})
        columns.push_back(p.name + "_" + c);
    for (const auto &r : out.reactions)
      for (const char *c : {"fx", "fy", "fz"})
        columns.push_back(r.name + "_" + c);
    for (const auto &s : settings_.sections)
      for (const char *c : {"fx", "fy", "fz", "nodal_fx", "nodal_fy", "nodal_fz"})
        columns.push_back(s.name + "_" + c);
    columns.push_back("max_plastic_strain");
    columns.push_back("max_von_mises");
    if (!dynamic)
      {
        columns.push_back("newton_iterations");
        columns.push_back("cutbacks");
      }
    history_ = std::make_unique<dsem::CsvWriter>(folder.path("history.csv"), columns);
    for (const auto &line : settings_.sample_lines)
      line_files_.push_back(std::make_unique<dsem::CsvWriter>(
        folder.path("line_" + line.name + ".csv"),
        std::vector<std::string>{"time", "s", "x", "y", "z", "ux", "uy", "uz", "stress_xx", "stress_yy", "stress_zz",
                                 "stress_xy", "stress_xz", "stress_yz", "von_mises", "plastic_strain"}));
  }

  void FemRunner::record_history(std::size_t step, double time, const EnergyRow &e, const std::vector<double> &extra)
  {
    const auto start = Clock::now();
    // Every quantity is collective; only rank 0 writes.
    std::vector<double> row{double(step), time, e.kinetic, e.strain, e.external_work, e.dissipated, e.balance_error};
    for (const auto &probe : problem_->probes())
      {
        const auto u = problem_->mean_displacement(probe);
        row.insert(row.end(), {u[0], u[1], u[2]});
      }
    for (const auto &reaction : problem_->reaction_regions())
      {
        const auto f = problem_->reaction_force(reaction);
        row.insert(row.end(), {f[0], f[1], f[2]});
      }
    for (std::size_t i = 0; i < settings_.sections.size(); ++i)
      {
        const auto &s = settings_.sections[i];
        const auto f = post_->section_force(s.axis, s.position);
        row.insert(row.end(), {f[0], f[1], f[2]});
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const auto g = nodal_sections_[i] ? post_->section_force_from_nodal_forces(s.axis, s.position)
                                          : dealii::Tensor<1, 3>({nan, nan, nan});
        row.insert(row.end(), {g[0], g[1], g[2]});
      }
    row.push_back(post_->max_plastic_strain());
    row.push_back(post_->max_von_mises());
    row.insert(row.end(), extra.begin(), extra.end());
    if (is_root_)
      history_->add_row(row);
    output_seconds_ += seconds_since(start);
  }

  void FemRunner::record_fields(dsem::RunFolder &folder, double time)
  {
    const auto start = Clock::now();
    if (problem_->model().output.write_fields)
      post_->write_fields(folder.directory(), "fields", time);
    for (std::size_t l = 0; l < line_ids_.size(); ++l)
      {
        const auto &line = settings_.sample_lines[l];
        const auto samples = post_->sample(line_ids_[l]);
        const auto points = line_points(line);
        if (!is_root_)
          continue;
        const double length = points.front().distance(points.back());
        for (std::size_t i = 0; i < samples.size(); ++i)
          {
            const auto &s = samples[i];
            line_files_[l]->add_row({time, length * i / (points.size() - 1), points[i][0], points[i][1], points[i][2],
                                     s.displacement[0], s.displacement[1], s.displacement[2], s.stress[0][0],
                                     s.stress[1][1], s.stress[2][2], s.stress[0][1], s.stress[0][2], s.stress[1][2],
                                     s.von_mises, s.plastic_strain});
          }
      }
    output_seconds_ += seconds_since(start);
  }

  void FemRunner::run(dsem::RunFolder &folder, nlohmann::json &summary)
  {
    const fem::SolidMechanicsProblem &p = *problem_;
    const bool dynamic = p.model().analysis.type == dsem::Analysis::Type::dynamic;
    if (is_root_)
      {
        std::ostringstream s;
        s << "FEM: Q" << settings_.degree << (settings_.b_bar ? " (B-bar)" : "") << ", "
          << p.triangulation().n_global_active_cells() << " cells, " << p.n_dofs() << " DoFs, "
          << dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) << " MPI rank(s), "
          << (p.is_plastic() ? "J2 plasticity" : "linear elastic") << ", "
          << (dynamic ? "explicit dynamics" : "static Newton") << "; set-up " << format(setup_seconds_) << " s";
        folder.message(s.str());
      }
    if (is_root_)
      {
        for (std::size_t i = 0; i < p.probes().size(); ++i)
          folder.message("probe " + p.model().output.probes[i].name + " (" + p.probes()[i].region().text + "): " +
                         fem::RegionSelection::measure_name(p.probes()[i].measure_kind()) + " mean over " +
                         std::to_string(p.probes()[i].n_nodes()) + " nodes");
        for (std::size_t i = 0; i < p.reaction_regions().size(); ++i)
          folder.message("reaction " + p.model().output.reactions[i].name + " (" +
                         p.reaction_regions()[i].region().text + "): sum over " +
                         std::to_string(p.reaction_regions()[i].n_nodes()) + " nodes");
      }
    open_outputs(folder, dynamic);
    if (buckling_)
      run_buckling(folder, summary);
    else if (dynamic)
      run_dynamic(folder, summary);
    else
      run_static(folder, summary);
    fill_results(summary);
    if (buckling_)
      {
        summary["outputs"]["buckling"] = "buckling.csv";
        summary["outputs"]["modes"] = p.model().output.write_fields && !buckling_->modes().empty() ? "modes.xdmf" : "";
      }
  }

  void FemRunner::run_buckling(dsem::RunFolder &folder, nlohmann::json &summary)
  {
    fem::SolidMechanicsProblem &p = *problem_;
    const fem::FemSettings::Buckling &settings = settings_.buckling;
    const auto start = Clock::now();
    post_->update();
    record_history(0, 0.0, EnergyRow{}, {0.0, 0.0});

    const fem::StaticSolver::StepReport step = buckling_->compute_prestress();
    EnergyRow e;
    e.strain = p.elastic_energy();
    e.external_work = buckling_->prestress_work();
    e.balance_error = (e.external_work - e.strain) / std::max({std::abs(e.external_work), e.strain, 1e-300});
    post_->update();
    record_history(1, settings.reference_time, e, {double(step.n_newton_iterations), double(step.n_cutbacks)});
    record_fields(folder, settings.reference_time);
    std::vector<dealii::Tensor<1, 3>> reference_reactions;
    for (const auto &region : p.reaction_regions())
      reference_reactions.push_back(p.reaction_force(region));
    if (is_root_)
      folder.message("prestress at the reference time " + format(settings.reference_time) + ": " +
                     std::to_string(step.n_newton_iterations) + " Newton iterations, max von Mises " +
                     format(post_->max_von_mises()) + " Pa");

    buckling_->solve();
    const std::vector<fem::LinearBuckling::Mode> &modes = buckling_->modes();
    const dsem::OutputSettings &out = p.model().output;
    nlohmann::json factors = nlohmann::json::array(), residuals = nlohmann::json::array();
    nlohmann::json critical = nlohmann::json::object();
    for (std::size_t r = 0; r < reference_reactions.size(); ++r)
      critical[out.reactions[r].name] = nlohmann::json::array();
    if (is_root_)
      {
        std::vector<std::string> columns{"mode", "factor", "residual"};
        for (const auto &r : out.reactions)
          for (const char *c : {"fx", "fy", "fz"})
            columns.push_back(r.name + "_" + c);
        dsem::CsvWriter csv(folder.path("buckling.csv"), columns);
        for (std::size_t k = 0; k < modes.size(); ++k)
          {
            std::vector<double> row{double(k + 1), modes[k].factor, modes[k].residual};
            for (const auto &f : reference_reactions)
              row.insert(row.end(), {modes[k].factor * f[0], modes[k].factor * f[1], modes[k].factor * f[2]});
            csv.add_row(row);
          }
      }
    for (std::size_t k = 0; k < modes.size(); ++k)
      {
        factors.push_back(modes[k].factor);
        residuals.push_back(modes[k].residual);
        for (std::size_t r = 0; r < reference_reactions.size(); ++r)
          {
            const dealii::Tensor<1, 3> f = modes[k].factor * reference_reactions[r];
            critical[out.reactions[r].name].push_back({f[0], f[1], f[2]});
          }
        if (is_root_)
          folder.message("buckling mode " + std::to_string(k + 1) + ": factor " + format(modes[k].factor) +
                         " (residual " + format(modes[k].residual) + ")");
      }
    if (is_root_ && modes.empty())
      folder.message("no positive buckling factor among the " + std::to_string(settings.n_modes) +
                     " largest eigenvalues: the reference load does not buckle this model");
    if (out.write_fields && !modes.empty())
      buckling_->write_modes(folder.directory(), "modes");
    summary["buckling"] = {{"reference_time", settings.reference_time},
                           {"modes_requested", settings.n_modes},
                           {"factors", factors},
                           {"residuals", residuals},
                           {"nonpositive_eigenvalues", buckling_->n_nonpositive()},
                           {"critical_reaction_forces", critical},
                           {"eigensolver", "ARPACK symmetric Lanczos, OP = K^-1 (-K_sigma), MUMPS"},
                           {"eigenvalue_selection", buckling_->selection()},
                           {"lanczos_vectors", buckling_->n_arnoldi_vectors()},
                           {"eigen_tolerance", settings.tolerance},
                           {"prestress_newton_iterations", step.n_newton_iterations},
                           {"assembly_s", buckling_->assembly_seconds()},
                           {"factorization_s", buckling_->factorization_seconds()},
                           {"eigensolver_s", buckling_->eigensolver_seconds()},
                           {"solve_s", seconds_since(start) - output_seconds_}};
    if (onset_)
      run_finite_strain_onset(folder, summary, modes.empty() ? 0.0 : modes.front().factor);
  }

  void FemRunner::run_finite_strain_onset(dsem::RunFolder &folder, nlohmann::json &summary, double linear_factor)
  {
    const fem::FemSettings::Buckling &settings = settings_.buckling;
    if (!(linear_factor > 0))
      throw dsem::RunFailure("finite strain onset: the linear analysis found no buckling factor to start from");
    const auto start = Clock::now();
    const double t_linear = linear_factor * settings.reference_time;
    if (is_root_)
      folder.message("finite-strain onset: marching from " + format(settings.onset_start * t_linear) + " s ...");
    // One line per equilibrium: an 80 x 40 x 1 Q2 plate takes about a minute for each.
    onset_->set_progress([&](double t, bool definite, double below, double above) {
      if (is_root_)
        folder.message(dsem::format("  equilibrium at t = %.6g s (%.4f x linear): tangent ", t, t / t_linear) +
                       (definite ? "positive definite" : "indefinite") +
                       dsem::format("; onset in [%.6g, %.6g] s (%.3g min so far)", below, above,
                                    seconds_since(start) / 60));
    });
    const fem::FiniteStrainOnset::Onset onset =
      onset_->find_onset(t_linear, settings.onset_start, settings.onset_step, settings.onset_bisections);
    nlohmann::json critical = nlohmann::json::object();
    const dsem::OutputSettings &out = problem_->model().output;
    for (std::size_t r = 0; r < problem_->reaction_regions().size(); ++r)
      {
        const dealii::Tensor<1, 3> f = onset_->reaction(problem_->reaction_regions()[r]);
        critical[out.reactions[r].name] = {f[0], f[1], f[2]};
      }
    if (is_root_)
      folder.message("finite-strain onset at t = " + format(onset.time) + " s = " + format(onset.time / t_linear) +
                     " x the linear critical time (bracket " + format(onset.bracket) + ", " +
                     std::to_string(onset.n_solves) + " equilibria)");
    summary["finite_strain_onset"] = {{"time", onset.time},
                                      {"factor", onset.time / settings.reference_time},
                                      {"over_linear", onset.time / t_linear},
                                      {"bracket", onset.bracket},
                                      {"equilibria", onset.n_solves},
                                      {"bisections", settings.onset_bisections},
                                      {"reaction_forces", critical},
                                      {"model", "total-Lagrangian Saint Venant-Kirchhoff, full Gauss integration"},
                                      {"criterion", "first loss of positive definiteness of the tangent (its Cholesky fails)"},
                                      {"solve_s", seconds_since(start)}};
  }

  void FemRunner::run_static(dsem::RunFolder &folder, nlohmann::json &summary)
  {
    fem::SolidMechanicsProblem &p = *problem_;
    const dsem::Analysis &analysis = p.model().analysis;
    const dsem::OutputSettings &out = p.model().output;
    fem::StaticSolver solver(p);
    const std::size_t n = analysis.n_load_steps;
    const auto start = Clock::now();
    dsem::ProgressLine progress("fem static", analysis.end_time);

    auto energies = [&]() {
      EnergyRow e;
      e.strain = p.elastic_energy();
      e.external_work = solver.external_work();
      e.dissipated = p.plastic_dissipation();
      const double scale = std::max({std::abs(e.external_work), e.strain + e.dissipated, 1e-300});
      e.balance_error = (e.external_work - e.strain - e.dissipated) / scale;
      return e;
    };
    std::size_t first_step = 1;
    if (restart_)
      {
        fem::FemCheckpoint::restore(restart_->content, p, solver);
        first_step = restart_->step + 1;
        if (is_root_)
          folder.message("restart from " + restart_->file + " at load step " + std::to_string(restart_->step) +
                         " (t = " + format(p.time()) + ")");
      }
    post_->update();
    record_history(first_step - 1, p.time(), energies(), {0.0, 0.0});
    record_fields(folder, p.time());
    // Checkpoints with every field output (collective; rank 0 writes).
    dsem::CheckpointRotation checkpoints(folder, out.n_kept_checkpoints);
    unsigned int max_iterations = 0;
    for (std::size_t k = first_step; k <= n; ++k)
      {
        const double t = analysis.end_time * double(k) / n;
        const fem::StaticSolver::StepReport step = solver.advance_to(t);
        max_iterations = std::max(max_iterations, step.n_newton_iterations);
        const bool history = dsem::OutputSettings::is_output_step(k, n, out.n_history_outputs);
        const bool fields = out.is_field_step(k, n, analysis.end_time * double(k - 1) / n, t);
        if (history || fields)
          post_->update();
        if (history)
          record_history(k, t, energies(), {double(step.n_newton_iterations), double(step.n_cutbacks)});
        if (fields)
          record_fields(folder, t);
        if (fields)
          checkpoints.write(k, [&](const std::filesystem::path &file) { fem::FemCheckpoint::write(file, p, solver, k); });
        progress.update(k, t, "Newton " + std::to_string(step.n_newton_iterations) + " it");
        if (is_root_ && (step.n_cutbacks > 0 || n <= 50 || fields))
          folder.message("step " + std::to_string(k) + "/" + std::to_string(n) + " t = " + format(t) + ": " +
                         std::to_string(step.n_newton_iterations) + " Newton iterations, " +
                         std::to_string(step.n_cutbacks) + " cut-backs");
      }
    progress.finish(n, analysis.end_time);
    const EnergyRow e = energies();
    summary["static"] = {{"load_steps", n},
                         {"newton_iterations", solver.total_newton_iterations()},
                         {"max_newton_iterations_per_step", max_iterations},
                         {"cutbacks", solver.total_cutbacks()},
                         {"energy_balance_error", e.balance_error},
                         {"solve_s", seconds_since(start) - output_seconds_}};
  }

  void FemRunner::run_dynamic(dsem::RunFolder &folder, nlohmann::json &summary)
  {
    fem::SolidMechanicsProblem &p = *problem_;
    const dsem::Analysis &analysis = p.model().analysis;
    const dsem::OutputSettings &out = p.model().output;
    fem::ExplicitDynamics dynamics(p, time_step_);
    std::size_t first_step = 1;
    double worst_balance = 0;
    if (restart_)
      {
        fem::FemCheckpoint::restore(restart_->content, p, dynamics);
        first_step = restart_->step + 1;
        worst_balance = restart_->content.run.empty() ? 0.0 : restart_->content.run[0];
      }
    else
      dynamics.initialize();
    const std::size_t n = static_cast<std::size_t>(std::llround(analysis.end_time / time_step_));
    if (is_root_)
      folder.message("explicit dynamics: time step " + format(time_step_) + " s (stability limit " +
                     format(critical_time_step_) + " s), " + std::to_string(n) + " steps");
    if (restart_ && is_root_)
      folder.message("restart from " + restart_->file + " at step " + std::to_string(restart_->step) +
                     " (t = " + format(p.time()) + ")");
    const auto start = Clock::now();
    dsem::ProgressLine progress("fem dynamic", analysis.end_time);
    auto energies = [&]() {
      const fem::ExplicitDynamics::Energies &d = dynamics.energies();
      EnergyRow e;
      e.kinetic = d.kinetic;
      e.strain = d.internal - p.plastic_dissipation();
      e.external_work = d.external_work + d.reaction_work;
      e.dissipated = p.plastic_dissipation() + d.damping_work;
      e.balance_error = d.relative_balance();
      return e;
    };
    auto snapshot = [&](std::size_t k, double t, bool history, bool fields) {
      if (!history && !fields)
        return;
      if (!p.is_plastic())
        dynamics.synchronize_stresses();
      post_->update();
      if (history)
        record_history(k, t, energies(), {});
      if (fields)
        record_fields(folder, t);
    };
    snapshot(first_step - 1, p.time(), true, true);
    // Checkpoints with every field output (collective; rank 0 writes), after the snapshot has
    // brought the stresses up to date.
    dsem::CheckpointRotation checkpoints(folder, out.n_kept_checkpoints);
    for (std::size_t k = first_step; k <= n; ++k)
      {
        const double time_before = p.time();
        dynamics.advance();
        const double balance = dynamics.energies().relative_balance();
        worst_balance = std::max(worst_balance, std::abs(dynamics.energies().balance()));
        const bool fields = out.is_field_step(k, n, time_before, p.time());
        snapshot(k, p.time(), dsem::OutputSettings::is_output_step(k, n, out.n_history_outputs), fields);
        if (fields)
          checkpoints.write(k, [&](const std::filesystem::path &file) {
            fem::FemCheckpoint::write(file, p, dynamics, {worst_balance});
          });
        progress.update(k, p.time(), "energy error " + format(balance));
      }
    progress.finish(n, p.time());
    const auto &d = dynamics.energies();
    summary["dynamic"] = {{"time_step_s", time_step_},
                          {"critical_time_step_s", critical_time_step_},
                          {"steps", n},
                          {"rayleigh_alpha", settings_.rayleigh_alpha},
                          {"rayleigh_beta", settings_.rayleigh_beta},
                          {"energy",
                           {{"kinetic", d.kinetic},
                            {"internal", d.internal},
                            {"external_work", d.external_work},
                            {"reaction_work", d.reaction_work},
                            {"damping_work", d.damping_work},
                            {"plastic_dissipation", p.plastic_dissipation()},
                            {"initial", d.initial}}},
                          // max |balance| over the run / the largest energy scale of the run
                          {"max_relative_energy_error", worst_balance / std::max(d.peak, 1e-300)},
                          {"solve_s", seconds_since(start) - output_seconds_}};
  }

  void FemRunner::fill_results(nlohmann::json &summary) const
  {
    const fem::SolidMechanicsProblem &p = *problem_;
    nlohmann::json probes = nlohmann::json::object(), reactions = nlohmann::json::object(),
                   sections = nlohmann::json::object(), nodal_sections = nlohmann::json::object();
    for (std::size_t i = 0; i < p.probes().size(); ++i)
      {
        const auto u = p.mean_displacement(p.probes()[i]);
        probes[p.model().output.probes[i].name] = {u[0], u[1], u[2]};
      }
    for (std::size_t i = 0; i < p.reaction_regions().size(); ++i)
      {
        const auto f = p.reaction_force(p.reaction_regions()[i]);
        reactions[p.model().output.reactions[i].name] = {f[0], f[1], f[2]};
      }
    for (std::size_t i = 0; i < settings_.sections.size(); ++i)
      {
        const auto &s = settings_.sections[i];
        const auto f = post_->section_force(s.axis, s.position);
        sections[s.name] = {f[0], f[1], f[2]};
        if (nodal_sections_[i])
          {
            const auto g = post_->section_force_from_nodal_forces(s.axis, s.position);
            nodal_sections[s.name] = {g[0], g[1], g[2]};
          }
      }
    const char *solver = settings_.linear_solver == fem::FemSettings::LinearSolver::direct ? "direct" : "cg-amg";
    nlohmann::json lines = nlohmann::json::array();
    for (const auto &line : settings_.sample_lines)
      lines.push_back("line_" + line.name + ".csv");
    summary["method"] = "fem";
    summary["fem"] = {{"degree", settings_.degree},
                      {"b_bar", settings_.b_bar},
                      {"cells", p.triangulation().n_global_active_cells()},
                      {"dofs", p.n_dofs()},
                      {"volume", p.volume()},
                      {"mpi_ranks", dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD)},
                      {"linear_solver", solver},
                      {"mesh_file", settings_.mesh_file},
                      {"setup_s", setup_seconds_},
                      {"output_s", output_seconds_}};
    summary["results"] = {{"time", p.time()},
                          {"probes_mean_displacement", probes},
                          {"reaction_forces", reactions},
                          {"section_forces", sections},
                          {"section_forces_nodal", nodal_sections},
                          {"max_von_mises", post_->max_von_mises()},
                          {"max_plastic_strain", post_->max_plastic_strain()},
                          {"plastic_volume_fraction", post_->plastic_volume() / p.volume()},
                          {"elastic_energy", p.elastic_energy()},
                          {"plastic_dissipation", p.plastic_dissipation()}};
    summary["outputs"] = {{"fields", p.model().output.write_fields ? "fields.xdmf" : ""},
                          {"history", "history.csv"},
                          {"lines", lines}};
  }
} // namespace dsemfem
