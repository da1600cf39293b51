#include "apps/report/DynamicBucklingReport.h"

#include "apps/commands/SceneRunner.h"
#include "apps/report/LoadPeaks.h"
#include "apps/report/ReportOutput.h"
#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"
#include "dsem/base/RunFailure.h"
#include "dsem/base/Stopwatch.h"
#include "dsem/io/AtomicFile.h"
#include "dsem/io/RunFolder.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace dsemfem
{
  namespace
  {
    const std::vector<std::string> known_rules{"uniform", "cell", "seed", "calibrated"};

    bool has_name(const std::vector<dsem::NamedRegion> &regions, const std::string &name)
    {
      return std::any_of(regions.begin(), regions.end(), [&](const dsem::NamedRegion &r) { return r.name == name; });
    }

    // history.csv as columns by name.
    std::map<std::string, std::vector<double>> read_history(const std::filesystem::path &file)
    {
      std::ifstream in(file);
      std::string line;
      if (!std::getline(in, line))
        throw dsem::RunFailure("cannot read " + file.string());
      std::vector<std::string> names;
      std::stringstream header(line);
      for (std::string name; std::getline(header, name, ',');)
        names.push_back(name);
      std::map<std::string, std::vector<double>> columns;
      while (std::getline(in, line))
        {
          std::stringstream row(line);
          std::size_t k = 0;
          for (std::string cell; std::getline(row, cell, ',') && k < names.size(); ++k)
            columns[names[k]].push_back(std::strtod(cell.c_str(), nullptr));
        }
      return columns;
    }

    const std::vector<double> &column(const std::map<std::string, std::vector<double>> &h, const std::string &name,
                                      const std::filesystem::path &file)
    {
      const auto it = h.find(name);
      if (it == h.end())
        throw dsem::RunFailure("column " + name + " missing in " + file.string());
      return it->second;
    }

    double max_of(const std::vector<double> &v)
    {
      return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
    }
  } // namespace

  DynamicBucklingReport::DynamicBucklingReport(const Options &options)
    : options_(options)
  {
    if (options_.rules.empty())
      throw dsem::InputError("--rules", "(empty)", "boundary rules among uniform, cell, seed, calibrated");
    for (const std::string &rule : options_.rules)
      if (std::find(known_rules.begin(), known_rules.end(), rule) == known_rules.end())
        throw dsem::InputError("--rules", rule, "boundary rules among uniform, cell, seed, calibrated");
    if (!(options_.smoothing_window >= 0) || !std::isfinite(options_.smoothing_window))
      throw dsem::InputError("--smoothing", std::to_string(options_.smoothing_window),
                             "a moving-average window [s] >= 0 (0: no smoothing)");
    if (!(options_.peak_drop > 0 && options_.peak_drop < 1))
      throw dsem::InputError("--peak-drop", std::to_string(options_.peak_drop),
                             "a fraction of the largest smoothed load in (0, 1)");
    // Every run's scene is read and its model built now, so bad input writes nothing.
    for (const std::string &rule : options_.rules)
      {
        auto scene = read_scene(options_.scene_file, options_.overrides, rule_overrides(rule));
        const dsem::Model &model = scene->model();
        if (scene->modules().name != "dsem")
          throw dsem::InputError("modules", scene->modules().name, "dsem (the dynamic buckling runs are DSEM runs)",
                                 options_.scene_file);
        if (model.analysis.type != dsem::Analysis::Type::dynamic)
          throw dsem::InputError("Analysis/type", "static", "dynamic (the platen moves at constant velocity)",
                                 options_.scene_file);
        if (!has_name(model.output.reactions, options_.load_reaction))
          throw dsem::InputError("--load-reaction", options_.load_reaction,
                                 "the name of an Output/reactions entry of the scene (the loading end)");
        for (const std::string *probe : {&options_.end_probe, &options_.deflection_probe})
          if (!has_name(model.output.probes, *probe))
            throw dsem::InputError(probe == &options_.end_probe ? "--end-probe" : "--deflection-probe", *probe,
                                   "the name of an Output/probes entry of the scene");
        SceneRunner::make(*scene);
      }
    if (options_.fem_reference)
      {
        auto fem = read_scene(options_.scene_file, options_.overrides, fem_overrides());
        SceneRunner::make(*fem);
      }
  }

  std::vector<std::string> DynamicBucklingReport::rule_overrides(const std::string &rule) const
  {
    return {"DSEM/boundary rule = " + rule};
  }

  std::vector<std::string> DynamicBucklingReport::fem_overrides() const
  {
    // The same strip, elastic, without the imperfection pressure, prestressed by the platen's
    // displacement at a small time (a linear analysis: the factor scales any reference).
    return {"modules = fem",
            "Analysis/type = static",
            "Analysis/end time = 1e-4",
            "Analysis/load steps = 1",
            "Material/plasticity = none",
            "Loads/pressure = ",
            "Loads/forces = ",
            "Output/field outputs = 1",
            "Output/field times = ",
            "Buckling/enabled = true",
            "Buckling/reference time = 1e-4",
            "Buckling/number of modes = 2"};
  }

  nlohmann::json DynamicBucklingReport::run()
  {
    auto base = read_scene(options_.scene_file, options_.overrides, {});
    dsem::RunFolder folder(options_.out, options_.force);
    return complete_folder(folder, [&]() {
      base->write_resolved(folder.path("scene.prm"));
      return produce(folder);
    });
  }

  nlohmann::json DynamicBucklingReport::produce(dsem::RunFolder &folder) const
  {
    const dsem::Stopwatch report_start;
    auto base = read_scene(options_.scene_file, options_.overrides, {});
    const dsem::Model &model = base->model();
    const double area = model.geometry.size[1] * model.geometry.size[2];
    const double squash_load = model.material.yield_stress * area;
    nlohmann::json report{{"scene", options_.scene_file},
                          {"title", model.title},
                          {"overrides", options_.overrides},
                          {"cross_section_area", area},
                          {"yield_stress", model.material.yield_stress},
                          {"squash_load", squash_load},
                          {"smoothing_window_s", options_.smoothing_window},
                          {"peak_drop_fraction", options_.peak_drop},
                          {"load_reaction", options_.load_reaction},
                          {"end_probe", options_.end_probe},
                          {"deflection_probe", options_.deflection_probe}};

    // The FEM linear buckling load of the same strip (elastic; the onset the platen load would
    // reach without plasticity).
    double fem_load = 0;
    if (options_.fem_reference)
      {
        folder.message("FEM linear buckling of the strip (reference)");
        auto scene = read_scene(options_.scene_file, options_.overrides, fem_overrides());
        auto runner = SceneRunner::make(*scene);
        const dsem::Stopwatch start;
        nlohmann::json s;
        {
          dsem::RunFolder sub(folder.directory() / "fem_buckling", true, false);
          scene->write_resolved(sub.path("scene.prm"));
          runner->run(sub, s);
          s["completed"] = true;
          sub.write_summary(s);
        }
        const auto &b = s.at("buckling");
        const auto &critical = b.at("critical_reaction_forces").at(options_.load_reaction);
        if (critical.empty())
          throw dsem::RunFailure("the FEM buckling analysis of the strip found no buckling mode");
        fem_load = std::abs(critical.at(0).at(0).get<double>());
        report["fem_buckling"] = {{"folder", "fem_buckling"},
                                  {"critical_load", fem_load},
                                  {"factors", b.at("factors")},
                                  {"wall_s", start.seconds()}};
        folder.message("FEM linear buckling load " + std::to_string(fem_load) + " N; squash load sigma_y A = " +
                       std::to_string(squash_load) + " N");
      }

    std::ostringstream peaks_csv;
    peaks_csv.precision(17);
    peaks_csv << "rule,peak,time,shortening,load,raw_load,load_over_squash,load_over_fem_buckling\n";
    nlohmann::json runs = nlohmann::json::array();
    for (const std::string &rule : options_.rules)
      {
        folder.message("DSEM dynamic run, boundary rule " + rule + " -> " + rule + "/");
        auto scene = read_scene(options_.scene_file, options_.overrides, rule_overrides(rule));
        auto runner = SceneRunner::make(*scene);
        const dsem::Stopwatch start;
        nlohmann::json s;
        const std::filesystem::path directory = folder.directory() / rule;
        {
          dsem::RunFolder sub(directory, true);
          scene->write_resolved(sub.path("scene.prm"));
          try
            {
              runner->run(sub, s);
            }
          catch (const dsem::RunFailure &e)
            {
              sub.record_failure(e.what());
              throw dsem::RunFailure("the " + rule + " run failed: " + e.what());
            }
          s["completed"] = true;
          s["wall_time_s"] = start.seconds();
          sub.write_summary(s);
        }
        const double wall = start.seconds();
        const std::filesystem::path history_file = directory / "history.csv";
        const auto h = read_history(history_file);
        const auto &t = column(h, "time", history_file);
        const auto &f = column(h, options_.load_reaction + "_fx", history_file);
        const auto &u = column(h, options_.end_probe + "_ux", history_file);
        const auto &w = column(h, options_.deflection_probe + "_uz", history_file);
        std::vector<double> load(f.size()), shortening(u.size());
        for (std::size_t i = 0; i < f.size(); ++i)
          load[i] = -f[i], shortening[i] = -u[i]; // compression and shortening positive

        const LoadPeaks finder(t, shortening, load);
        const std::vector<double> smooth = finder.smoothed(options_.smoothing_window);
        const double drop = options_.peak_drop * max_of(smooth);
        const std::vector<LoadPeaks::Peak> peaks = drop > 0 ? finder.find(options_.smoothing_window, drop)
                                                            : std::vector<LoadPeaks::Peak>{};
        nlohmann::json peak_json = nlohmann::json::array();
        for (std::size_t k = 0; k < peaks.size(); ++k)
          {
            const LoadPeaks::Peak &p = peaks[k];
            const double over_fem = fem_load > 0 ? p.load / fem_load : 0.0;
            peak_json.push_back({{"time", p.time},
                                 {"shortening", p.displacement},
                                 {"load", p.load},
                                 {"raw_load", p.raw_load},
                                 {"load_over_squash", p.load / squash_load},
                                 {"load_over_fem_buckling", over_fem}});
            peaks_csv << rule << "," << k + 1 << "," << p.time << "," << p.displacement << "," << p.load << ","
                      << p.raw_load << "," << p.load / squash_load << "," << over_fem << "\n";
          }
        const double radius = s.at("dsem").at("radius").get<double>();
        const auto &contacts = column(h, "contacts", history_file);
        const auto &overlap = column(h, "max_contact_overlap", history_file);
        std::size_t rows_in_contact = 0;
        for (double c : contacts)
          rows_in_contact += c > 0 ? 1 : 0;
        double max_w = 0;
        for (double v : w)
          max_w = std::max(max_w, std::abs(v));
        nlohmann::json r{{"rule", rule},
                         {"folder", rule},
                         {"spheres", s.at("dsem").at("n_spheres")},
                         {"radius", radius},
                         {"time_step", s.at("time_step_used")},
                         {"steps", s.at("n_steps")},
                         {"wall_s", wall},
                         {"sphere_steps_per_second", s.at("sphere_steps_per_second")},
                         {"final_shortening", shortening.back()},
                         {"max_deflection", max_w},
                         {"max_load", max_of(load)},
                         {"max_smoothed_load", max_of(smooth)},
                         {"peaks", peak_json},
                         {"n_peaks", peaks.size()},
                         {"peaks_decreasing", LoadPeaks::decreasing(peaks)},
                         {"max_contacts", max_of(contacts)},
                         {"history_rows_with_contact", rows_in_contact},
                         {"history_rows", contacts.size()},
                         {"max_overlap", max_of(overlap)},
                         {"max_overlap_over_radius", max_of(overlap) / radius},
                         {"balance_error_max", s.at("energies").at("balance_error_max")},
                         {"plastic_work", s.at("energies").at("plastic_work")}};
        if (!peaks.empty())
          {
            r["first_peak_load"] = peaks.front().load;
            r["first_peak_over_squash"] = peaks.front().load / squash_load;
            if (fem_load > 0)
              r["first_peak_over_fem_buckling"] = peaks.front().load / fem_load;
          }
        folder.message("  " + rule + ": " + std::to_string(peaks.size()) + " peaks" +
                       (peaks.empty() ? std::string()
                                      : ", first " + std::to_string(peaks.front().load) + " N at " +
                                          std::to_string(1e3 * peaks.front().displacement) + " mm") +
                       ", max overlap " + std::to_string(max_of(overlap) / radius) + " r, " +
                       std::to_string(wall) + " s");
        runs.push_back(r);
      }
    report["runs"] = runs;
    report["elapsed_s"] = report_start.seconds();
    dsem::AtomicFile::write(folder.path("peaks.csv"), peaks_csv.str());
    dsem::AtomicFile::write(folder.path("report.json"), report.dump(2) + "\n");

    if (options_.plots)
      run_plot_script(folder, "plot_dynamic_buckling.py", "report.json and peaks.csv");
    return {{"report", "report.md"},
            {"data", "report.json"},
            {"elapsed_s", report_start.seconds()},
            {"squash_load", squash_load},
            {"fem_buckling_load", fem_load},
            {"runs", runs}};
  }
} // namespace dsemfem
