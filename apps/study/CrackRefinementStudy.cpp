#include "apps/study/CrackRefinementStudy.h"

#include "apps/report/CsvText.h"
#include "apps/report/ReportOutput.h"
#include "apps/scene/CouplingSection.h"
#include "apps/scene/DsemSection.h"
#include "apps/scene/FemSection.h"
#include "apps/scene/Scene.h"
#include "apps/study/CrackedPlateSolver.h"
#include "dsem/base/NumberText.h"
#include "dsem/base/Stopwatch.h"
#include "dsem/io/AtomicFile.h"
#include "dsem/io/RunFolder.h"
#include "dsem/model/CentreCrackLefm.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <thread>

namespace dsemfem
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    std::string text(double v) { return dsem::number_text(v, 4); }

    // One solve of the study: an FEM reference mesh or a hybrid resolution.
    struct Run
    {
      std::string method; // fem | hybrid
      std::string rule;   // hybrid: the boundary rule
      unsigned int layers = 0;
      double spacing = nan; // hybrid: L
      double cell = 0;      // FE cell size
      unsigned int degree = 0;
      CrackedPlateSolver::Result result;
      double error = nan; // (COD - reference) / reference
    };

    std::string label(const Run &r)
    {
      if (r.method == "fem")
        return "FEM Q" + std::to_string(r.degree) + ", cells of " + text(1e3 * r.cell) + " mm";
      return "hybrid " + r.rule + ", " + std::to_string(r.layers) + " layers (L = " + text(1e3 * r.spacing) + " mm)";
    }

    std::string file_label(const Run &r)
    {
      std::ostringstream s;
      if (r.method == "fem")
        s << "fem_h" << 1e3 * r.cell << "mm";
      else
        s << "hybrid_" << r.rule << "_" << r.layers << "layers";
      return s.str();
    }

    // Order p of a sequence f_i with a constant refinement ratio from three successive values:
    // (f0 - f1) / (f1 - f2) = ratio^p. NaN when the differences do not shrink monotonically.
    double observed_order(double f0, double f1, double f2, double ratio)
    {
      const double d1 = f0 - f1, d2 = f1 - f2;
      if (!(d1 * d2 > 0) || !(std::abs(d2) < std::abs(d1)))
        return nan;
      return std::log(d1 / d2) / std::log(ratio);
    }

    nlohmann::json run_json(const Run &r)
    {
      return {{"method", r.method},
              {"rule", r.method == "hybrid" ? nlohmann::json(r.rule) : nlohmann::json()},
              {"layers", r.method == "hybrid" ? nlohmann::json(r.layers) : nlohmann::json()},
              {"spacing_m", json_number(r.spacing)},
              {"fe_cell_m", r.cell},
              {"fe_degree", r.degree},
              {"spheres", r.result.spheres},
              {"fem_dofs", r.result.fem_dofs},
              {"unknowns", r.result.unknowns},
              {"cod_m", r.result.cod},
              {"error", json_number(r.error)},
              {"far_field_stress_reached_pa", r.result.far_field_stress},
              {"setup_s", r.result.setup_s},
              {"solve_s", r.result.solve_s},
              {"time_s", r.result.time_s()},
              {"label", label(r)}};
    }
  } // namespace

  CrackRefinementStudy::CrackRefinementStudy(const Options &options)
    : options_(options), parameters_(CrackRefinementParameters::read(options.overrides))
  {
    // Every scene of the study is read and its method sections parsed now, so that bad input
    // stops before any output.
    const CrackRefinementParameters &p = parameters_;
    for (unsigned int k = 0; k <= p.reference_refinements; ++k)
      {
        const auto scene = CrackedPlateSolver::read_scene(
          CrackedPlateSolver::fem_overrides(p, p.reference_cell_size / double(1u << k), p.reference_degree));
        FemSection::parse(scene->prm(), scene->file_name());
      }
    for (const std::string &rule : p.rules())
      for (const unsigned int layers : p.layers)
        {
          const auto scene = CrackedPlateSolver::read_scene(CrackedPlateSolver::hybrid_overrides(p, layers, rule));
          FemSection::parse(scene->prm(), scene->file_name());
          DsemSection::parse(scene->prm());
          CouplingSection::parse(scene->prm());
        }
  }

  nlohmann::json CrackRefinementStudy::run()
  {
    dsem::RunFolder folder(options_.out, options_.force);
    return complete_folder(folder, [&]() {
      std::ostringstream listing;
      CrackRefinementParameters::print(listing, options_.overrides);
      dsem::AtomicFile::write(folder.path("parameters.prm"), listing.str());
      return produce(folder);
    });
  }

  nlohmann::json CrackRefinementStudy::produce(dsem::RunFolder &folder) const
  {
    const dsem::Stopwatch study_start;
    const CrackRefinementParameters &p = parameters_;
    const std::filesystem::path scenes = folder.path("scenes");
    std::filesystem::create_directories(scenes);
    const std::vector<std::string> rules = p.rules();
    const std::size_t n_runs = p.reference_refinements + 1 + rules.size() * p.layers.size();
    folder.message("crack-refinement study: plate " + text(1e3 * p.length) + " x " + text(1e3 * p.width) + " x " +
                   text(1e3 * p.thickness) + " mm, crack " + text(1e3 * p.crack_length) + " mm, quarter model, COD at " +
                   text(p.far_field_stress / 1e6) + " MPa; " + std::to_string(n_runs) + " solves");
    std::vector<Run> runs;
    auto solve = [&](Run run, const std::vector<std::string> &overrides) {
      const auto scene = CrackedPlateSolver::read_scene(overrides);
      scene->write_resolved(scenes / (file_label(run) + ".prm"));
      CrackedPlateSolver solver(p, *scene);
      run.result = solver.solve();
      const auto &r = run.result;
      folder.message("[" + std::to_string(runs.size() + 1) + "/" + std::to_string(n_runs) + "] " + label(run) + ": " +
                     (r.spheres ? std::to_string(r.spheres) + " spheres, " : std::string()) +
                     std::to_string(r.fem_dofs) + " FE DoFs, " + std::to_string(r.unknowns) + " unknowns; COD = " +
                     dsem::number_text(1e6 * r.cod, 7) + " um; " + text(r.setup_s) + " s set-up + " +
                     text(r.solve_s) + " s solve");
      runs.push_back(run);
    };

    // ---- FEM reference: the quarter refined, extrapolated -------------------------------------
    for (unsigned int k = 0; k <= p.reference_refinements; ++k)
      {
        Run run;
        run.method = "fem";
        run.cell = p.reference_cell_size / double(1u << k);
        run.degree = p.reference_degree;
        solve(run, CrackedPlateSolver::fem_overrides(p, run.cell, run.degree));
      }
    const std::size_t n_fem = runs.size();
    double reference = runs.back().result.cod;
    double reference_order = nan;
    std::string reference_method = "finest mesh";
    if (n_fem >= 3)
      reference_order = observed_order(runs[n_fem - 3].result.cod, runs[n_fem - 2].result.cod,
                                       runs[n_fem - 1].result.cod, 2.0);
    else
      reference_order = 1.0; // the crack tip's r^(1/2) field limits the COD to O(h): assumed, not observed
    if (std::isfinite(reference_order))
      {
        const double f1 = runs[n_fem - 2].result.cod, f2 = runs[n_fem - 1].result.cod;
        reference = f2 + (f2 - f1) / (std::pow(2.0, reference_order) - 1);
        reference_method = n_fem >= 3 ? "Richardson extrapolation of the two finest meshes with the observed order"
                                      : "Richardson extrapolation of two meshes with the assumed order 1";
      }
    const double reference_uncertainty = std::abs(reference - runs.back().result.cod) / reference;
    for (Run &r : runs)
      r.error = (r.result.cod - reference) / reference;
    folder.message("reference COD = " + dsem::number_text(1e6 * reference, 7) + " um (" + reference_method +
                   (std::isfinite(reference_order) ? ", order " + text(reference_order) : std::string()) +
                   "; finest mesh " + text(100 * runs.back().error) + " % from it)");
    const double a = 0.5 * p.crack_length, b = 0.5 * p.width;
    const double lefm = dsem::CentreCrackLefm::opening(p.far_field_stress, a, b, p.young_modulus);

    // ---- hybrid: each rule at each resolution ---------------------------------------------------
    nlohmann::json series = nlohmann::json::array();
    bool all_decrease = true;
    for (const std::string &rule : rules)
      {
        const std::size_t first = runs.size();
        for (const unsigned int layers : p.layers)
          {
            Run run;
            run.method = "hybrid";
            run.rule = rule;
            run.layers = layers;
            run.spacing = p.spacing(layers);
            run.cell = p.fe_cell_size;
            run.degree = p.fe_degree;
            solve(run, CrackedPlateSolver::hybrid_overrides(p, layers, rule));
            runs.back().error = (runs.back().result.cod - reference) / reference;
            folder.message("  error against the reference: " + text(100 * runs.back().error) + " %");
          }
        // Rates: against the reference from successive errors, and reference-free from three
        // successive values; the hybrid's own extrapolated limit from the finest three.
        nlohmann::json rates_reference = nlohmann::json::array(), rates_self = nlohmann::json::array();
        bool decreasing = true;
        for (std::size_t i = first; i + 1 < runs.size(); ++i)
          {
            const double ratio = runs[i].spacing / runs[i + 1].spacing;
            rates_reference.push_back(
              json_number(std::log(std::abs(runs[i].error) / std::abs(runs[i + 1].error)) / std::log(ratio)));
            decreasing = decreasing && std::abs(runs[i + 1].error) < std::abs(runs[i].error);
          }
        double limit = nan, self_order = nan;
        for (std::size_t i = first; i + 2 < runs.size(); ++i)
          {
            const double ratio = runs[i + 1].spacing / runs[i + 2].spacing;
            self_order = observed_order(runs[i].result.cod, runs[i + 1].result.cod, runs[i + 2].result.cod, ratio);
            rates_self.push_back(json_number(self_order));
            if (std::isfinite(self_order))
              limit = runs[i + 2].result.cod +
                      (runs[i + 2].result.cod - runs[i + 1].result.cod) / (std::pow(ratio, self_order) - 1);
            else
              limit = nan;
          }
        all_decrease = all_decrease && decreasing;
        nlohmann::json rows = nlohmann::json::array();
        for (std::size_t i = first; i < runs.size(); ++i)
          rows.push_back({{"layers", runs[i].layers},
                          {"spacing_m", runs[i].spacing},
                          {"spheres", runs[i].result.spheres},
                          {"fem_dofs", runs[i].result.fem_dofs},
                          {"cod_m", runs[i].result.cod},
                          {"error", runs[i].error},
                          {"time_s", runs[i].result.time_s()}});
        series.push_back({{"rule", rule},
                          {"runs", rows},
                          {"errors_decrease", decreasing},
                          {"rates_against_reference", rates_reference},
                          {"rates_from_successive_differences", rates_self},
                          {"extrapolated_cod_m", json_number(limit)},
                          {"extrapolated_error", json_number((limit - reference) / reference)},
                          {"finest_error", runs.back().error}});
        std::string rate_text;
        for (const auto &r : rates_reference)
          rate_text += (rate_text.empty() ? "" : ", ") + (r.is_null() ? std::string("-") : text(r.get<double>()));
        folder.message("hybrid " + rule + ": errors " + (decreasing ? "decrease" : "do NOT decrease") +
                       " with refinement; rates against the reference " + rate_text +
                       (std::isfinite(limit) ? "; extrapolated limit " + text(100 * (limit - reference) / reference) +
                                                 " % from the reference"
                                             : std::string()));
      }

    // ---- files ------------------------------------------------------------------------------------
    CsvText results({"run", "method", "rule", "layers", "spacing_m", "fe_cell_m", "fe_degree", "spheres", "fem_dofs",
                     "unknowns", "cod_m", "error", "far_field_stress_reached_pa", "setup_s", "solve_s", "time_s"});
    CsvText profiles({"run", "method", "rule", "layers", "fe_cell_m", "y_m", "opening_m"});
    nlohmann::json run_list = nlohmann::json::array();
    for (std::size_t i = 0; i < runs.size(); ++i)
      {
        const Run &r = runs[i];
        results.add(i, r.method, r.rule, r.layers, r.spacing, r.cell, r.degree, r.result.spheres, r.result.fem_dofs,
                    r.result.unknowns, r.result.cod, r.error, r.result.far_field_stress, r.result.setup_s,
                    r.result.solve_s, r.result.time_s());
        for (std::size_t k = 0; k < r.result.profile_y.size(); ++k)
          profiles.add(i, r.method, r.rule, r.layers, r.cell, r.result.profile_y[k], r.result.profile_opening[k]);
        run_list.push_back(run_json(r));
      }
    dsem::AtomicFile::write(folder.path("results.csv"), results.str());
    dsem::AtomicFile::write(folder.path("profiles.csv"), profiles.str());

    nlohmann::json fem_meshes = nlohmann::json::array();
    for (std::size_t i = 0; i < n_fem; ++i)
      fem_meshes.push_back({{"fe_cell_m", runs[i].cell},
                            {"dofs", runs[i].result.fem_dofs},
                            {"cod_m", runs[i].result.cod},
                            {"time_s", runs[i].result.time_s()}});
    const nlohmann::json reference_json{{"cod_m", reference},
                                        {"method", reference_method},
                                        {"order", json_number(reference_order)},
                                        {"finest_mesh_difference", reference_uncertainty},
                                        {"meshes", fem_meshes}};
    const nlohmann::json lefm_json{{"cod_m", lefm},
                                   {"width_factor", dsem::CentreCrackLefm::width_factor(a / b)},
                                   {"reference_over_lefm", reference / lefm},
                                   {"note", "plane stress, remote uniform tension (Tada); the study's grips are clamped"}};
    const nlohmann::json plate{{"length_m", p.length},         {"width_m", p.width},
                               {"thickness_m", p.thickness},   {"crack_length_m", p.crack_length},
                               {"young_modulus_pa", p.young_modulus}, {"poisson_ratio", p.poisson_ratio},
                               {"far_field_stress_pa", p.far_field_stress}};
    const nlohmann::json hybrid{{"fe_cell_m", p.fe_cell_size},     {"fe_degree", p.fe_degree},
                                {"patch_depth_m", p.patch_depth},   {"patch_margin_m", p.patch_margin},
                                {"overlap_cells", p.overlap_cells}, {"weight_profile", p.weight_profile},
                                {"weight_floor", p.weight_floor},   {"layers", p.layers},
                                {"rules", rules}};
    const double elapsed = study_start.seconds();
    const nlohmann::json report{{"study", "crack-refinement"},
                                {"overrides", options_.overrides},
                                {"plate", plate},
                                {"hybrid", hybrid},
                                {"reference", reference_json},
                                {"lefm", lefm_json},
                                {"series", series},
                                {"runs", run_list},
                                {"hardware_threads", std::thread::hardware_concurrency()},
                                {"elapsed_s", elapsed}};
    dsem::AtomicFile::write(folder.path("report.json"), report.dump(2) + "\n");
    if (p.plots)
      run_plot_script(folder, "plot_crack_refinement.py", "report.json, results.csv and profiles.csv");
    return {{"study", "crack-refinement"},
            {"report", p.plots ? nlohmann::json("report.md") : nlohmann::json()},
            {"data", "report.json"},
            {"reference_cod_m", reference},
            {"lefm_cod_m", lefm},
            {"series", series},
            {"converging", all_decrease},
            {"elapsed_s", study_start.seconds()}};
  }
} // namespace dsemfem
