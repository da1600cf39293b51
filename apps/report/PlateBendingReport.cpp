#include "apps/report/PlateBendingReport.h"
#include "dsem/base/NumberText.h"

#include "apps/report/CsvText.h"
#include "apps/report/DsemPlateSolver.h"
#include "apps/report/FemPlateSolver.h"
#include "apps/report/HybridPlateSolver.h"
#include "apps/report/PlateBendingBenchmark.h"
#include "apps/report/PlateComparison.h"
#include "apps/report/ReportOutput.h"
#include "apps/scene/DsemSection.h"
#include "apps/scene/FemSection.h"
#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"
#include "dsem/base/RunFailure.h"
#include "dsem/base/Stopwatch.h"
#include "dsem/io/AtomicFile.h"
#include "dsem/io/RunFolder.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

namespace dsemfem
{
  namespace
  {
    constexpr unsigned int fem_line_points = 121; // per line of the FEM's own profiles
    constexpr double convergence_target = 1e-3;   // FEM reference: refined until changes < 0.1%
    // The hybrid model: patch over the central 40% of each side (16% of the area), FE cells of
    // a/20, the lattice of 5 layers (L = t/4, so 4 spacings per FE cell at a/t = 20).
    constexpr double hybrid_patch_fraction = 0.4;
    constexpr unsigned int hybrid_fem_cells = 20;
    constexpr unsigned int hybrid_layers = 5;

    std::string text(double v) { return dsem::number_text(v, 6); }

    std::string mesh_text(const std::array<unsigned int, 3> &m)
    {
      return std::to_string(m[0]) + "x" + std::to_string(m[1]) + "x" + std::to_string(m[2]);
    }

    // One solved configuration: an FEM mesh or a DSEM variant at some layer count.
    struct RunRecord
    {
      std::string method; // fem | dsem
      std::string variant;
      std::string description;
      unsigned int layers = 0;
      std::string mesh;
      unsigned long unknowns = 0;
      double time_s = 0;
      bool completed = true;
      std::string failure;
      nlohmann::json details = nlohmann::json::object();
      std::vector<PlateMeasurement> measurements;
      std::vector<std::array<std::vector<PlateMeasurement::Point>, 2>> reference_at_points; // FEM ref
      std::vector<PlateComparison> comparisons; // against the FEM reference, per measurement
    };

    double worst(const std::vector<PlateComparison> &c, double PlateComparison::*member)
    {
      double w = PlateComparison::nan;
      for (const auto &x : c)
        if (!std::isnan(x.*member))
          w = std::isnan(w) ? x.*member : std::max(w, x.*member);
      return w;
    }

    double worst_component(const std::vector<PlateComparison> &c, int component)
    {
      double w = PlateComparison::nan;
      for (const auto &x : c)
        if (!std::isnan(x.displacement[component]))
          w = std::isnan(w) ? x.displacement[component] : std::max(w, x.displacement[component]);
      return w;
    }

    nlohmann::json run_json(const RunRecord &r)
    {
      nlohmann::json j{{"method", r.method},
                       {"variant", r.variant},
                       {"description", r.description},
                       {"layers", r.method != "fem" ? nlohmann::json(r.layers) : nlohmann::json()},
                       {"mesh", r.mesh.empty() ? nlohmann::json() : nlohmann::json(r.mesh)},
                       {"unknowns", r.unknowns},
                       {"time_s", r.time_s},
                       {"completed", r.completed},
                       {"details", r.details}};
      if (!r.completed)
        j["failure"] = r.failure;
      // The run's figures: maxima over the comparison loads it reached.
      j["err_ux"] = json_number(worst_component(r.comparisons, 0));
      j["err_uy"] = json_number(worst_component(r.comparisons, 1));
      j["err_uz"] = json_number(worst_component(r.comparisons, 2));
      j["err_force"] = json_number(worst(r.comparisons, &PlateComparison::force));
      j["err_reaction"] = json_number(worst(r.comparisons, &PlateComparison::reaction));
      double overlap = PlateComparison::nan; // the worst (smallest) defined overlap
      for (const auto &c : r.comparisons)
        if (!std::isnan(c.plastic_overlap))
          overlap = std::isnan(overlap) ? c.plastic_overlap : std::min(overlap, c.plastic_overlap);
      j["plastic_overlap"] = json_number(overlap);
      nlohmann::json loads = nlohmann::json::array();
      for (std::size_t i = 0; i < r.comparisons.size(); ++i)
        {
          const auto &c = r.comparisons[i];
          const auto &m = r.measurements[i];
          loads.push_back({{"load_mpa", m.pressure / 1e6},
                           {"err_ux", json_number(c.displacement[0])},
                           {"err_uy", json_number(c.displacement[1])},
                           {"err_uz", json_number(c.displacement[2])},
                           {"err_line_I", {json_number(c.line_displacement[0][0]), json_number(c.line_displacement[0][1]),
                                           json_number(c.line_displacement[0][2])}},
                           {"err_line_II", {json_number(c.line_displacement[1][0]), json_number(c.line_displacement[1][1]),
                                            json_number(c.line_displacement[1][2])}},
                           {"err_force", json_number(c.force)},
                           {"err_reaction", json_number(c.reaction)},
                           {"plastic_overlap", json_number(c.plastic_overlap)},
                           {"plastic_area_m2", c.plastic_area_dsem},
                           {"reference_plastic_area_m2", c.plastic_area_fem},
                           {"section_shear_n", m.section_shear},
                           {"reaction_z_n", m.reaction_z},
                           {"max_plastic_strain", m.max_plastic_strain}});
        }
      j["loads"] = loads;
      return j;
    }
  } // namespace

  const std::vector<PlateBendingReport::Variant> &PlateBendingReport::all_variants()
  {
    static const std::vector<Variant> list{
      {"uniform-filled", "uniform rule (the seed's baseline), filled convention",
       {"DSEM/boundary rule = uniform", "DSEM/convention = filled"}},
      {"uniform-centres", "uniform rule, centres convention",
       {"DSEM/boundary rule = uniform", "DSEM/convention = centres"}},
      {"seed-filled", "seed per-class rule (reconstruction of the seed's revision), filled",
       {"DSEM/boundary rule = seed", "DSEM/convention = filled"}},
      {"seed-centres", "seed per-class rule, centres", {"DSEM/boundary rule = seed", "DSEM/convention = centres"}},
      {"cell-filled", "cell rule, filled convention", {"DSEM/boundary rule = cell", "DSEM/convention = filled"}},
      {"cell-centres", "cell rule, centres convention", {"DSEM/boundary rule = cell", "DSEM/convention = centres"}},
      {"calibrated", "calibrated through-thickness rule, centres, objective springs, j2",
       {"DSEM/boundary rule = calibrated", "DSEM/convention = centres"}},
      {"classic-cell", "classic pair springs (unstable at nu = 0.3, run anyway), cell rule, centres",
       {"DSEM/stiffness model = classic", "DSEM/allow unstable model = true", "DSEM/boundary rule = cell",
        "DSEM/convention = centres"}},
      {"calibrated-spring", "calibrated rule with spring (bond) plasticity instead of j2",
       {"DSEM/boundary rule = calibrated", "DSEM/convention = centres", "Material/plasticity = spring"}}};
    return list;
  }

  PlateBendingReport::Size PlateBendingReport::parse_size(const std::string &t)
  {
    if (t == "small")
      return Size::small;
    if (t == "default")
      return Size::normal;
    if (t == "full")
      return Size::full;
    throw dsem::InputError("--size", t, "small, default or full");
  }

  PlateBendingReport::PlateBendingReport(const Options &options) : options_(options)
  {
    const Size size = options_.size;
    if (options_.fem_meshes.empty())
      {
        options_.fem_meshes = {{{12, 12, 2}}};
        if (size != Size::small)
          options_.fem_meshes.insert(options_.fem_meshes.end(), {{{24, 24, 2}}, {{36, 36, 3}}, {{48, 48, 4}}});
        if (size == Size::full)
          options_.fem_meshes.push_back({{60, 60, 5}});
      }
    if (options_.layers.empty())
      options_.layers = size == Size::small ? std::vector<unsigned int>{3}
                        : size == Size::normal ? std::vector<unsigned int>{3, 5}
                                               : std::vector<unsigned int>{3, 5, 7, 9};
    for (const unsigned int l : options_.layers)
      if (l < 2)
        throw dsem::InputError("--layers", std::to_string(l), "layer counts >= 2");
    std::vector<std::string> names = options_.variants;
    if (names.empty())
      {
        if (size == Size::small)
          names = {"calibrated"};
        else
          for (const auto &v : all_variants())
            names.push_back(v.name);
      }
    for (const std::string &name : names)
      {
        auto it = std::find_if(all_variants().begin(), all_variants().end(),
                               [&](const Variant &v) { return v.name == name; });
        if (it == all_variants().end())
          {
            std::string known;
            for (const auto &v : all_variants())
              known += (known.empty() ? "" : ", ") + v.name;
            throw dsem::InputError("--variants", name, known);
          }
        variants_.push_back(*it);
      }
    // Layer refinement of the best rule, and (full size) of the seed's baseline, if selected.
    for (const char *name : {"calibrated", "uniform-filled"})
      if (std::find(names.begin(), names.end(), name) != names.end() &&
          (size == Size::full || std::string(name) == "calibrated" || !options_.variants.empty()))
        refinement_variants_.push_back(name);

    hybrid_ = options_.hybrid < 0 ? size != Size::small : options_.hybrid > 0;

    // Every configuration is read and parsed now, so that bad input stops before any output.
    auto base = read_scene(options_.scene_file, options_.overrides, {});
    const PlateBendingBenchmark benchmark(base->model(), options_.loads);
    // The quarter model needs the plate clamped on exactly its four lateral faces and even meshes.
    const auto &constraints = base->model().constraints;
    fem_quarter_ = options_.fem_quarter && constraints.size() == 4;
    for (const auto &c : constraints)
      fem_quarter_ = fem_quarter_ && c.type == dsem::Constraint::Type::fixed && c.components[0] && c.components[1] &&
                     c.components[2] && c.region.kind == dsem::Region::Kind::face && c.region.axis < 2;
    for (const auto &m : options_.fem_meshes)
      {
        if (m[0] < 1 || m[1] < 1 || m[2] < 1)
          throw dsem::InputError("--fem-meshes", mesh_text(m), "meshes NXxNYxNZ with positive counts");
        fem_quarter_ = fem_quarter_ && m[0] % 2 == 0 && m[1] % 2 == 0;
      }
    for (const auto &m : options_.fem_meshes)
      FemSection::parse(read_scene(options_.scene_file, options_.overrides, fem_overrides(benchmark, m))->prm(),
                        options_.scene_file);
    for (const auto &v : variants_)
      for (const unsigned int l : options_.layers)
        {
          auto overrides = v.overrides;
          overrides.push_back("DSEM/layers = " + std::to_string(l));
          DsemSection::parse(read_scene(options_.scene_file, options_.overrides, overrides)->prm());
        }
  }

  std::vector<std::string> PlateBendingReport::fem_overrides(const PlateBendingBenchmark &benchmark,
                                                             const std::array<unsigned int, 3> &m) const
  {
    // The report measures itself: no scene sample lines, sections or probes in the FEM runs.
    std::vector<std::string> o{"FEM/sample lines = ", "FEM/sections = ", "Output/probes = "};
    const unsigned int q = fem_quarter_ ? 2 : 1;
    o.push_back("FEM/subdivisions = " + std::to_string(m[0] / q) + ", " + std::to_string(m[1] / q) + ", " +
                std::to_string(m[2]));
    if (fem_quarter_)
      {
        std::ostringstream size;
        size.precision(17);
        size << "Geometry/size = " << 0.5 * benchmark.length_x() << ", " << 0.5 * benchmark.length_y() << ", "
             << benchmark.thickness();
        o.push_back(size.str());
        o.push_back("Boundary conditions/constraints = x- : fixed; y- : fixed; x+ : fixed x; y+ : fixed y");
      }
    return o;
  }

  nlohmann::json PlateBendingReport::run()
  {
    auto base = read_scene(options_.scene_file, options_.overrides, {});
    const PlateBendingBenchmark benchmark(base->model(), options_.loads);
    dsem::RunFolder folder(options_.out, options_.force);
    return complete_folder(folder, [&]() {
      base->write_resolved(folder.path("scene.prm"));
      return produce(folder, benchmark);
    });
  }

  nlohmann::json PlateBendingReport::produce(dsem::RunFolder &folder, const PlateBendingBenchmark &benchmark) const
  {
    const dsem::Stopwatch report_start;
    const std::filesystem::path fields_directory = folder.path("fields");
    std::filesystem::create_directories(fields_directory);
    if (fem_quarter_)
      folder.message("FEM on the quarter x < a/2, y < b/2 with symmetry conditions (mesh sizes below are the whole "
                     "plate's equivalents)");
    folder.message("plate-bending report: " + options_.scene_file + ", plate " + text(benchmark.length_x()) + " x " +
                   text(benchmark.length_y()) + " x " + text(benchmark.thickness()) + " m, " +
                   std::to_string(benchmark.n_load_steps()) + " load steps");

    // ---- FEM reference and its convergence -----------------------------------------------------
    std::vector<RunRecord> fem_runs;
    std::unique_ptr<FemPlateSolver> reference;
    nlohmann::json convergence = nlohmann::json::array();
    bool converged = false;
    for (std::size_t i = 0; i < options_.fem_meshes.size() && !converged; ++i)
      {
        const auto &m = options_.fem_meshes[i];
        auto scene = read_scene(options_.scene_file, options_.overrides, fem_overrides(benchmark, m));
        auto solver = std::make_unique<FemPlateSolver>(*scene, benchmark, fem_quarter_);
        folder.message("FEM " + solver->label() + ": " + std::to_string(solver->n_dofs()) + " DoFs");
        solver->solve(folder, fem_line_points, fields_directory, "fem_" + mesh_text(m));
        RunRecord r;
        r.method = "fem";
        r.variant = "fem-" + mesh_text(m);
        r.description = "FEM " + solver->label() + (solver->settings().b_bar ? " B-bar" : "");
        r.mesh = mesh_text(m);
        r.unknowns = solver->n_dofs();
        r.time_s = solver->setup_seconds() + solver->solve_seconds();
        r.measurements = solver->measurements();
        r.details = {{"cells", solver->n_cells()}, {"newton_iterations", solver->newton_iterations()}};
        if (!fem_runs.empty())
          {
            // Change from the previous mesh, at this mesh's points.
            const RunRecord &previous = fem_runs.back();
            nlohmann::json row{{"mesh", r.mesh}, {"previous", previous.mesh}, {"dofs", r.unknowns}, {"time_s", r.time_s}};
            double largest = 0;
            nlohmann::json loads = nlohmann::json::array();
            for (std::size_t k = 0; k < r.measurements.size(); ++k)
              {
                const PlateComparison c(benchmark, previous.measurements[k], r.measurements[k].line_displacements,
                                        r.measurements[k]);
                largest = std::max({largest, c.max_displacement_error(), c.force});
                loads.push_back({{"load_mpa", r.measurements[k].pressure / 1e6},
                                 {"change_ux", json_number(c.displacement[0])},
                                 {"change_uy", json_number(c.displacement[1])},
                                 {"change_uz", json_number(c.displacement[2])},
                                 {"change_force", json_number(c.force)},
                                 {"plastic_overlap", json_number(c.plastic_overlap)}});
              }
            row["loads"] = loads;
            row["largest_change"] = largest;
            converged = largest < convergence_target;
            convergence.push_back(row);
            folder.message("FEM " + r.mesh + " vs " + previous.mesh + ": largest change " + text(100 * largest) + " %");
          }
        fem_runs.push_back(std::move(r));
        reference = std::move(solver);
      }
    const RunRecord &reference_run = fem_runs.back();
    // A run's measurements against the reference, the FEM resampled at the run's own points.
    auto compare = [&](RunRecord &r, bool log) {
      for (std::size_t k = 0; k < r.measurements.size(); ++k)
        {
          std::array<std::vector<PlateMeasurement::Point>, 2> at;
          for (unsigned int l = 0; l < 2; ++l)
            at[l] = reference->displacements(k, r.measurements[k].line_points[l]);
          r.reference_at_points.push_back(at);
          r.comparisons.emplace_back(benchmark, r.measurements[k], at, reference_run.measurements[k]);
          const auto &c = r.comparisons.back();
          if (log)
            folder.message("  p = " + text(r.measurements[k].pressure / 1e6) + " MPa: err ux " +
                           text(100 * c.displacement[0]) + " %, uy " + text(100 * c.displacement[1]) + " %, uz " +
                           text(100 * c.displacement[2]) + " %, force " + text(100 * c.force) +
                           " %, plastic overlap " + text(c.plastic_overlap));
        }
    };
    // The coarser meshes against the reference (the FEM's own error-versus-time curve).
    for (RunRecord &r : fem_runs)
      compare(r, false);

    // ---- DSEM variants, then layer refinement ---------------------------------------------------
    struct Job
    {
      Variant variant;
      unsigned int layers;
    };
    std::vector<Job> jobs;
    for (const auto &v : variants_)
      jobs.push_back({v, options_.layers.front()});
    for (std::size_t l = 1; l < options_.layers.size(); ++l)
      for (const auto &name : refinement_variants_)
        for (const auto &v : variants_)
          if (v.name == name)
            jobs.push_back({v, options_.layers[l]});
    std::vector<RunRecord> dsem_runs;
    // One lattice-carrying run (a DSEM variant or the hybrid): build_and_solve() creates `solver`
    // and solves; a failed or refused run is recorded in r, not fatal. Then r is compared with
    // the reference and kept.
    auto run_lattice_method = [&](RunRecord &r, const std::string &name, auto &solver, auto &&build_and_solve) {
      const dsem::Stopwatch start;
      try
        {
          build_and_solve();
        }
      catch (const dsem::RunFailure &e)
        {
          r.completed = false;
          r.failure = e.what();
          folder.message(name + " failed: " + r.failure);
        }
      catch (const dsem::InputError &e)
        {
          r.completed = false;
          r.failure = e.what();
          folder.message(name + " refused: " + r.failure);
        }
      r.time_s = solver ? solver->setup_seconds() + solver->solve_seconds()
                        : start.seconds();
      if (solver)
        {
          r.measurements = solver->measurements();
          r.details["newton_iterations"] = solver->newton_iterations();
        }
      compare(r, true);
      dsem_runs.push_back(std::move(r));
    };
    for (std::size_t j = 0; j < jobs.size(); ++j)
      {
        const Job &job = jobs[j];
        auto overrides = job.variant.overrides;
        overrides.push_back("DSEM/layers = " + std::to_string(job.layers));
        auto scene = read_scene(options_.scene_file, options_.overrides, overrides);
        RunRecord r;
        r.method = "dsem";
        r.variant = job.variant.name;
        r.description = job.variant.description;
        r.layers = job.layers;
        const std::string name = job.variant.name + "_" + std::to_string(job.layers) + "layers";
        std::unique_ptr<DsemPlateSolver> solver;
        run_lattice_method(r, "DSEM " + name, solver, [&]() {
          solver = std::make_unique<DsemPlateSolver>(*scene, benchmark);
          r.unknowns = 3 * solver->n_spheres();
          r.details = {{"spheres", solver->n_spheres()},
                       {"radius_m", solver->radius()},
                       {"boundary_sphere_fraction", solver->boundary_fraction()}};
          folder.message("[" + std::to_string(j + 1) + "/" + std::to_string(jobs.size()) + "] DSEM " + name + ": " +
                         std::to_string(solver->n_spheres()) + " spheres, r = " + text(solver->radius()) + " m, " +
                         text(100 * solver->boundary_fraction()) + " % on the boundary");
          // Fields of the best rule at every layer count.
          const bool fields = job.variant.name == "calibrated";
          solver->solve(folder, fields ? fields_directory : std::filesystem::path(), name);
        });
      }

    // ---- hybrid: DSEM patch inside the FEM -------------------------------------------------------
    if (hybrid_)
      {
        RunRecord r;
        r.method = "hybrid";
        r.variant = "hybrid";
        r.description = "FEM " + std::to_string(hybrid_fem_cells) + "x" + std::to_string(hybrid_fem_cells) +
                        "x2 Q2 with a calibrated DSEM patch over the central " +
                        std::to_string(int(100 * hybrid_patch_fraction)) + "% of each side";
        r.layers = hybrid_layers;
        r.mesh = std::to_string(hybrid_fem_cells) + "x" + std::to_string(hybrid_fem_cells) + "x2";
        std::unique_ptr<HybridPlateSolver> solver;
        run_lattice_method(r, "hybrid", solver, [&]() {
          auto scene = read_scene(options_.scene_file, options_.overrides,
                                  HybridPlateSolver::overrides(benchmark, hybrid_patch_fraction, hybrid_fem_cells,
                                                               hybrid_layers));
          solver = std::make_unique<HybridPlateSolver>(*scene, benchmark);
          r.unknowns = solver->n_unknowns();
          r.details = {{"spheres", solver->n_spheres()}, {"fem_dofs", solver->n_fem_dofs()}};
          folder.message("hybrid: " + r.description + ", " + std::to_string(solver->n_spheres()) + " spheres, " +
                         std::to_string(solver->n_unknowns()) + " unknowns");
          solver->solve(folder, fem_line_points);
        });
      }

    // ---- files ------------------------------------------------------------------------------------
    std::vector<const RunRecord *> all;
    for (const auto &r : fem_runs)
      all.push_back(&r);
    for (const auto &r : dsem_runs)
      all.push_back(&r);

    CsvText runs_csv({"run", "method", "variant", "layers", "mesh", "unknowns", "time_s", "completed", "load_mpa",
                      "err_ux", "err_uy", "err_uz", "err_force", "err_reaction", "plastic_overlap", "plastic_area_m2",
                      "reference_plastic_area_m2", "section_shear_n", "reaction_z_n", "max_plastic_strain"});
    CsvText profiles_csv({"run", "load_mpa", "line", "x", "y", "z", "ux", "uy", "uz", "ux_fem", "uy_fem", "uz_fem"});
    CsvText plastic_csv({"run", "load_mpa", "x", "y", "dx", "dy", "plastic_strain"});
    for (std::size_t i = 0; i < all.size(); ++i)
      {
        const RunRecord &r = *all[i];
        for (std::size_t k = 0; k < r.measurements.size(); ++k)
          {
            const PlateMeasurement &m = r.measurements[k];
            const PlateComparison &c = r.comparisons[k];
            runs_csv.add(i, r.method, r.variant, r.layers, r.mesh, r.unknowns, r.time_s, int(r.completed),
                         m.pressure / 1e6, c.displacement[0], c.displacement[1], c.displacement[2], c.force,
                         c.reaction, c.plastic_overlap, c.plastic_area_dsem, c.plastic_area_fem, m.section_shear,
                         m.reaction_z, m.max_plastic_strain);
            for (unsigned int l = 0; l < 2; ++l)
              for (std::size_t p = 0; p < m.line_points[l].size(); ++p)
                {
                  const auto &x = m.line_points[l][p];
                  const auto &u = m.line_displacements[l][p];
                  const auto &f = r.reference_at_points[k][l][p];
                  profiles_csv.add(i, m.pressure / 1e6, l == 0 ? "I" : "II", x[0], x[1], x[2], u[0], u[1], u[2], f[0],
                                   f[1], f[2]);
                }
            for (const auto &col : m.plastic_columns)
              plastic_csv.add(i, m.pressure / 1e6, col.x, col.y, col.dx, col.dy, col.plastic_strain);
          }
      }
    dsem::AtomicFile::write(folder.path("runs.csv"), runs_csv.str());
    dsem::AtomicFile::write(folder.path("profiles.csv"), profiles_csv.str());
    dsem::AtomicFile::write(folder.path("plastic_columns.csv"), plastic_csv.str());
    CsvText convergence_csv({"mesh", "previous", "dofs", "time_s", "load_mpa", "change_ux", "change_uy", "change_uz",
                             "change_force", "plastic_overlap"});
    for (const auto &row : convergence)
      for (const auto &l : row["loads"])
        {
          auto value = [&](const char *key) { return l[key].is_null() ? std::nan("") : l[key].get<double>(); };
          convergence_csv.add(row["mesh"].get<std::string>(), row["previous"].get<std::string>(),
                              row["dofs"].get<unsigned long>(), row["time_s"].get<double>(), value("load_mpa"),
                              value("change_ux"), value("change_uy"), value("change_uz"), value("change_force"),
                              value("plastic_overlap"));
        }
    dsem::AtomicFile::write(folder.path("fem_convergence.csv"), convergence_csv.str());

    // Best DSEM variant at the first layer count: the smallest worst error over the loads.
    nlohmann::json runs = nlohmann::json::array();
    for (const RunRecord *r : all)
      runs.push_back(run_json(*r));
    std::optional<std::size_t> best;
    double best_error = 0;
    for (std::size_t i = fem_runs.size(); i < all.size(); ++i)
      {
        const auto &j = runs[i];
        if (all[i]->method != "dsem" || !all[i]->completed || all[i]->layers != options_.layers.front())
          continue;
        double e = 0;
        for (const char *key : {"err_ux", "err_uy", "err_uz", "err_force"})
          if (!j[key].is_null())
            e = std::max(e, j[key].get<double>());
        if (!best || e < best_error)
          best = i, best_error = e;
      }
    nlohmann::json loads = nlohmann::json::array();
    for (const double p : benchmark.pressures())
      loads.push_back(p / 1e6);
    const double elapsed = report_start.seconds();
    nlohmann::json report{
      {"benchmark", "plate-bending"},
      {"scene", options_.scene_file},
      {"overrides", options_.overrides},
      {"plate_m", {benchmark.length_x(), benchmark.length_y(), benchmark.thickness()}},
      {"loads_mpa", loads},
      {"reference", {{"mesh", reference_run.mesh}, {"description", reference_run.description},
                     {"dofs", reference_run.unknowns}, {"quarter_model", fem_quarter_}}},
      {"fem_convergence", {{"target", convergence_target}, {"converged", converged}, {"steps", convergence}}},
      {"best_variant", best ? nlohmann::json{{"run", *best}, {"variant", all[*best]->variant},
                                             {"layers", all[*best]->layers}, {"worst_error", best_error}}
                            : nlohmann::json()},
      {"runs", runs},
      {"hardware_threads", std::thread::hardware_concurrency()},
      {"elapsed_s", elapsed}};
    dsem::AtomicFile::write(folder.path("report.json"), report.dump(2) + "\n");

    if (options_.plots)
      {
        run_plot_script(folder, "plot_plate_bending.py", "report.json and the CSV files");
      }
    nlohmann::json summary{{"report", "report.md"}, {"data", "report.json"}, {"elapsed_s", elapsed},
                           {"fem_reference", reference_run.mesh}, {"fem_converged", converged},
                           {"best_variant", report["best_variant"]}};
    return summary;
  }
} // namespace dsemfem
