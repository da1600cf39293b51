#include "apps/report/DynamicBucklingReport.h"

#include "apps/commands/SceneRunner.h"
#include "apps/report/LoadPeaks.h"
#include "apps/report/ReportOutput.h"
#include "apps/scene/DsemSection.h"
#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"
#include "dsem/base/NumberText.h"
#include "dsem/base/RunFailure.h"
#include "dsem/base/Stopwatch.h"
#include "dsem/io/AtomicFile.h"
#include "dsem/io/RunFolder.h"
#include "dsem/system/DsemSystem.h"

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

    // history.csv: column names and columns.
    DynamicBucklingReport::History read_history(const std::filesystem::path &file)
    {
      std::ifstream in(file);
      std::string line;
      if (!std::getline(in, line))
        throw dsem::RunFailure("cannot read " + file.string());
      DynamicBucklingReport::History h;
      std::stringstream header(line);
      for (std::string name; std::getline(header, name, ',');)
        h.names.push_back(name);
      for (const std::string &name : h.names)
        h.columns[name];
      while (std::getline(in, line))
        {
          std::vector<double> cells;
          std::stringstream row(line);
          for (std::string cell; cells.size() < h.names.size() && std::getline(row, cell, ',');)
            cells.push_back(std::strtod(cell.c_str(), nullptr));
          if (cells.size() < h.names.size()) // a row cut short: a run stopped while writing it
            continue;
          for (std::size_t k = 0; k < cells.size(); ++k)
            h.columns[h.names[k]].push_back(cells[k]);
        }
      return h;
    }

    void write_history(const std::filesystem::path &file, const DynamicBucklingReport::History &h)
    {
      std::ostringstream out;
      out.precision(17);
      for (std::size_t k = 0; k < h.names.size(); ++k)
        out << (k ? "," : "") << h.names[k];
      out << "\n";
      for (std::size_t i = 0; i < h.n_rows(); ++i)
        {
          for (std::size_t k = 0; k < h.names.size(); ++k)
            out << (k ? "," : "") << h.columns.at(h.names[k])[i];
          out << "\n";
        }
      dsem::AtomicFile::write(file, out.str());
    }

    const std::vector<double> &column(const DynamicBucklingReport::History &h, const std::string &name,
                                      const std::string &file)
    {
      const auto it = h.columns.find(name);
      if (it == h.columns.end())
        throw dsem::RunFailure("column " + name + " missing in " + file);
      return it->second;
    }

    double max_of(const std::vector<double> &v)
    {
      return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
    }

    // A path as the report's JSON names it: relative to the report folder where it can be.
    std::string path_from(const std::filesystem::path &report, const std::filesystem::path &target)
    {
      std::error_code error;
      const auto relative = std::filesystem::relative(std::filesystem::absolute(target),
                                                      std::filesystem::absolute(report), error);
      return error || relative.empty() ? std::filesystem::absolute(target).string() : relative.string();
    }

    bool lies_within(const std::filesystem::path &inner, const std::filesystem::path &outer)
    {
      const auto a = std::filesystem::weakly_canonical(std::filesystem::absolute(inner));
      const auto b = std::filesystem::weakly_canonical(std::filesystem::absolute(outer));
      return std::mismatch(b.begin(), b.end(), a.begin(), a.end()).first == b.end();
    }
  } // namespace

  DynamicBucklingReport::DynamicBucklingReport(const Options &options)
    : options_(options)
  {
    if (!options_.existing_runs.empty())
      {
        options_.rules.clear();
        for (const Options::ExistingRun &run : options_.existing_runs)
          options_.rules.push_back(run.rule);
      }
    if (options_.rules.empty())
      throw dsem::InputError("--rules", "(empty)", "boundary rules among uniform, cell, seed, calibrated");
    for (std::size_t k = 0; k < options_.rules.size(); ++k)
      {
        const std::string &rule = options_.rules[k];
        const std::string parameter = options_.existing_runs.empty() ? "--rules" : "--existing";
        if (std::find(known_rules.begin(), known_rules.end(), rule) == known_rules.end())
          throw dsem::InputError(parameter, rule, "boundary rules among uniform, cell, seed, calibrated");
        if (std::find(options_.rules.begin(), options_.rules.begin() + k, rule) != options_.rules.begin() + k)
          throw dsem::InputError(parameter, rule, "each boundary rule once");
      }
    if (!(options_.smoothing_window >= 0) || !std::isfinite(options_.smoothing_window))
      throw dsem::InputError("--smoothing", std::to_string(options_.smoothing_window),
                             "a moving-average window [s] >= 0 (0: no smoothing)");
    if (!(options_.peak_drop > 0 && options_.peak_drop < 1))
      throw dsem::InputError("--peak-drop", std::to_string(options_.peak_drop),
                             "a fraction of the largest smoothed load in (0, 1)");
    // Every run's scene is read and its model built now (existing runs read), so bad input
    // writes nothing.
    if (options_.existing_runs.empty())
      for (const std::string &rule : options_.rules)
        {
          auto scene = read_scene(options_.scene_file, options_.overrides, rule_overrides(rule));
          check_run_scene(*scene, options_.scene_file);
          SceneRunner::make(*scene);
        }
    else
      for (const Options::ExistingRun &run : options_.existing_runs)
        existing_.push_back(read_existing(run));
    if (options_.fem_reference)
      {
        const double end_time = read_scene(options_.scene_file, options_.overrides, {})->model().analysis.end_time;
        auto fem = read_scene(options_.scene_file, options_.overrides, fem_overrides(end_time));
        SceneRunner::make(*fem);
      }
  }

  void DynamicBucklingReport::check_run_scene(const Scene &scene, const std::string &source) const
  {
    const dsem::Model &model = scene.model();
    if (scene.modules().name != "dsem")
      throw dsem::InputError("modules", scene.modules().name, "dsem (the dynamic buckling runs are DSEM runs)", source);
    if (model.analysis.type != dsem::Analysis::Type::dynamic)
      throw dsem::InputError("Analysis/type", "static", "dynamic (the platen moves at constant velocity)", source);
    if (!has_name(model.output.reactions, options_.load_reaction))
      throw dsem::InputError("--load-reaction", options_.load_reaction,
                             "the name of an Output/reactions entry of the scene (the loading end)");
    for (const std::string *probe : {&options_.end_probe, &options_.deflection_probe})
      if (!has_name(model.output.probes, *probe))
        throw dsem::InputError(probe == &options_.end_probe ? "--end-probe" : "--deflection-probe", *probe,
                               "the name of an Output/probes entry of the scene");
  }

  DynamicBucklingReport::RestartChain
  DynamicBucklingReport::merge_restart_chain(const std::vector<std::filesystem::path> &folders)
  {
    RestartChain chain;
    History &merged = chain.history;
    for (std::size_t k = 0; k < folders.size(); ++k)
      {
        const std::filesystem::path file = folders[k] / "history.csv";
        History h = read_history(file);
        const std::vector<double> &t = column(h, "time", file.string());
        if (t.empty())
          throw dsem::InputError("--existing", folders[k].string(), "a run folder whose history.csv has rows");
        chain.folder_times.push_back({{t.front(), t.back()}});
        if (k == 0)
          {
            merged = std::move(h);
            continue;
          }
        if (h.names != merged.names)
          throw dsem::InputError("--existing", folders[k].string(),
                                 "a run of the same scene as " + folders[k - 1].string() + " (other history columns)");
        // A restart begins at a checkpoint of the run before; that run's rows may stop up to a few
        // history intervals after it (it was stopped) or before it (the rows after the last
        // history output of a stopped run).
        std::vector<double> &previous_time = merged.columns.at("time");
        double largest_interval = 0;
        for (std::size_t i = 1; i < previous_time.size(); ++i)
          largest_interval = std::max(largest_interval, previous_time[i] - previous_time[i - 1]);
        const double start = t.front();
        if (!(start > previous_time.front() && start <= previous_time.back() + 2 * largest_interval))
          throw dsem::InputError("--existing", folders[k].string(),
                                 "a run continued from a checkpoint of " + folders[k - 1].string() +
                                   " (its first time " + std::to_string(start) + " s within that run's times " +
                                   std::to_string(previous_time.front()) + " ... " +
                                   std::to_string(previous_time.back()) + " s)");
        const std::size_t keep = static_cast<std::size_t>(
          std::lower_bound(previous_time.begin(), previous_time.end(), start) - previous_time.begin());
        for (const std::string &name : merged.names)
          {
            std::vector<double> &c = merged.columns.at(name);
            c.resize(keep);
            const std::vector<double> &next = h.columns.at(name);
            c.insert(c.end(), next.begin(), next.end());
          }
      }
    return chain;
  }

  nlohmann::json DynamicBucklingReport::stopped_run_summary(const std::filesystem::path &folder,
                                                            const History &merged, double first_time)
  {
    auto scene = read_scene((folder / "scene.prm").string(), {}, {});
    const dsem::DsemSystem system(scene->model(), DsemSection::parse(scene->prm()));
    // The folder's rows are the merged history's from its first time on (the last folder is kept whole).
    const std::string file = (folder / "history.csv").string();
    const std::vector<double> &t = column(merged, "time", file), &step = column(merged, "step", file);
    const std::size_t first =
      static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), first_time) - t.begin());
    const double n_steps = step.back() - step[first];
    nlohmann::json s{{"dsem", {{"n_spheres", system.lattice().n_occupied_sites()}, {"radius", system.lattice().radius()}}},
                     {"time_step_used", n_steps > 0 ? nlohmann::json((t.back() - t[first]) / n_steps) : nullptr},
                     {"sphere_steps_per_second", nullptr}}; // its run time is not known
    std::ifstream failure(folder / dsem::RunFolder::failure_file);
    if (std::string line; failure && std::getline(failure, line))
      s["failure"] = line;
    return s;
  }

  DynamicBucklingReport::RunData DynamicBucklingReport::read_existing(const Options::ExistingRun &run) const
  {
    if (run.folders.empty())
      throw dsem::InputError("--existing", run.rule, "RULE=FOLDER[,FOLDER...] (at least one run folder)");
    auto base = read_scene(options_.scene_file, options_.overrides, {});
    for (const std::filesystem::path &folder : run.folders)
      {
        if (lies_within(folder, options_.out) || lies_within(options_.out, folder))
          throw dsem::InputError("--out", options_.out.string(),
                                 "a report folder apart from the existing run " + folder.string());
        for (const char *file : {"scene.prm", "history.csv"})
          if (!std::filesystem::is_regular_file(folder / file))
            throw dsem::InputError("--existing", folder.string(),
                                   std::string("a run folder of dsemfem run (it has no ") + file + ")");
        const std::string scene_file = (folder / "scene.prm").string();
        auto scene = read_scene(scene_file, {}, {});
        check_run_scene(*scene, scene_file);
        const std::string rule = scene->prm().get({"DSEM"}, "boundary rule");
        if (rule != run.rule)
          throw dsem::InputError("--existing", run.rule + "=" + folder.string(),
                                 "the folder's own boundary rule (" + rule + ")");
        const dsem::Model &m = scene->model();
        const dsem::Model &b = base->model();
        if (m.geometry.size != b.geometry.size || m.material.yield_stress != b.material.yield_stress)
          throw dsem::InputError("--existing", folder.string(),
                                 "a run of the report's scene " + options_.scene_file +
                                   " (the same geometry and yield stress: the squash load and the FEM reference "
                                   "come from it)");
      }
    const std::filesystem::path &last = run.folders.back();
    const bool last_completed = dsem::RunFolder::is_completed(last);

    RunData data;
    data.rule = run.rule;
    RestartChain chain = merge_restart_chain(run.folders);
    data.history = std::move(chain.history);
    data.history_file = "history_" + run.rule + ".csv"; // the merged history, written by produce()
    data.fields_folder = path_from(options_.out, last);

    // Figures: the last run's, the steps, wall times, balance and overlap over all. A last run
    // stopped before its end time (by hand, or by a failure) has no summary: its lattice is
    // rebuilt from its scene, its time step read off its history, and the report says so.
    const nlohmann::json s = last_completed ? nlohmann::json::parse(std::ifstream(last / dsem::RunFolder::summary_file))
                                            : stopped_run_summary(last, data.history, chain.folder_times.back()[0]);
    double wall = 0, balance = 0, overlap = 0;
    bool all_walls = true;
    nlohmann::json segments = nlohmann::json::array();
    for (std::size_t k = 0; k < run.folders.size(); ++k)
      {
        const std::filesystem::path &folder = run.folders[k];
        nlohmann::json segment{{"folder", path_from(options_.out, folder)},
                               {"first_time", chain.folder_times[k][0]},
                               {"last_time", chain.folder_times[k][1]}};
        if (dsem::RunFolder::is_completed(folder))
          {
            const nlohmann::json f = nlohmann::json::parse(std::ifstream(folder / dsem::RunFolder::summary_file));
            wall += f.value("wall_time_s", 0.0);
            balance = std::max(balance, f.at("energies").at("balance_error_max").get<double>());
            overlap = std::max(overlap, f.value("max_contact_overlap", 0.0));
            segment["wall_s"] = f.value("wall_time_s", 0.0);
          }
        else
          all_walls = false, segment["wall_s"] = nullptr; // stopped: its time is not known
        segments.push_back(segment);
      }
    const History &h = data.history;
    for (double e : column(h, "balance_error", data.history_file))
      balance = std::max(balance, std::abs(e));
    overlap = std::max(overlap, max_of(column(h, "max_contact_overlap", data.history_file)));
    const std::vector<double> &steps = column(h, "step", data.history_file);
    const std::vector<double> &plastic = column(h, "plastic_work", data.history_file);
    data.figures = {{"spheres", s.at("dsem").at("n_spheres")},
                    {"radius", s.at("dsem").at("radius")},
                    {"time_step", s.at("time_step_used")},
                    {"steps", steps.back() - steps.front()},
                    {"wall_s", wall},
                    {"wall_s_complete", all_walls},
                    {"sphere_steps_per_second", s.at("sphere_steps_per_second")},
                    {"balance_error_max", balance},
                    {"plastic_work", plastic.back()},
                    {"summary_max_overlap", overlap},
                    {"segments", segments},
                    {"last_folder_completed", last_completed}};
    if (!last_completed)
      {
        data.figures["stopped_at_time"] = chain.folder_times.back()[1];
        if (s.contains("failure"))
          data.figures["last_folder_failure"] = s.at("failure");
      }
    return data;
  }

  std::vector<std::string> DynamicBucklingReport::rule_overrides(const std::string &rule) const
  {
    return {"DSEM/boundary rule = " + rule};
  }

  std::vector<std::string> DynamicBucklingReport::fem_overrides(const double reference_time) const
  {
    // The same specimen, elastic, without the imperfection loads, prestressed by the platen's
    // displacement at the reference time (a linear analysis: the factor scales any reference).
    const std::string time = dsem::number_text(reference_time, 17);
    return {"modules = fem",
            "Analysis/type = static",
            "Analysis/end time = " + time,
            "Analysis/load steps = 1",
            "Material/plasticity = none",
            "Loads/pressure = ",
            "Loads/forces = ",
            "Output/field outputs = 1",
            "Output/field times = ",
            "Buckling/enabled = true",
            "Buckling/reference time = " + time,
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

  DynamicBucklingReport::RunData DynamicBucklingReport::run_rule(dsem::RunFolder &folder, const std::string &rule) const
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
    RunData data;
    data.rule = rule;
    data.history = read_history(directory / "history.csv");
    data.history_file = rule + "/history.csv";
    data.fields_folder = rule;
    data.figures = {{"spheres", s.at("dsem").at("n_spheres")},
                    {"radius", s.at("dsem").at("radius")},
                    {"time_step", s.at("time_step_used")},
                    {"steps", s.at("n_steps")},
                    {"wall_s", start.seconds()},
                    {"wall_s_complete", true},
                    {"sphere_steps_per_second", s.at("sphere_steps_per_second")},
                    {"balance_error_max", s.at("energies").at("balance_error_max")},
                    {"plastic_work", s.at("energies").at("plastic_work")},
                    {"summary_max_overlap", s.value("max_contact_overlap", 0.0)}};
    return data;
  }

  nlohmann::json DynamicBucklingReport::analyse(dsem::RunFolder &folder, const RunData &run, double squash_load,
                                                double fem_load, std::ostream &peaks_csv) const
  {
    const History &h = run.history;
    const std::string &file = run.history_file;
    const auto &t = column(h, "time", file);
    const auto &f = column(h, options_.load_reaction + "_fx", file);
    const auto &u = column(h, options_.end_probe + "_ux", file);
    const auto &w = column(h, options_.deflection_probe + "_uz", file);
    std::vector<double> load(f.size()), shortening(u.size());
    for (std::size_t i = 0; i < f.size(); ++i)
      load[i] = -f[i], shortening[i] = -u[i]; // compression and shortening positive

    const LoadPeaks finder(t, shortening, load);
    const std::vector<double> smooth = finder.smoothed(options_.smoothing_window);
    const double drop = options_.peak_drop * max_of(smooth);
    const std::vector<LoadPeaks::Peak> peaks =
      drop > 0 ? finder.find(options_.smoothing_window, drop) : std::vector<LoadPeaks::Peak>{};
    const double radius = run.figures.at("radius").get<double>();
    const auto &contacts = column(h, "contacts", file);
    const auto &overlap = column(h, "max_contact_overlap", file);
    // Whether self-contact is active while a peak is carried: the contact pairs and the largest
    // overlap of the history rows within the smoothing window around it.
    nlohmann::json peak_json = nlohmann::json::array();
    std::vector<LoadPeaks::Peak> contact_peaks;
    for (std::size_t k = 0; k < peaks.size(); ++k)
      {
        const LoadPeaks::Peak &p = peaks[k];
        const double over_fem = fem_load > 0 ? p.load / fem_load : 0.0;
        const double pairs = finder.largest_around(contacts, p, options_.smoothing_window);
        const double overlap_over_r = finder.largest_around(overlap, p, options_.smoothing_window) / radius;
        if (pairs > 0)
          contact_peaks.push_back(p);
        peak_json.push_back({{"time", p.time},
                             {"shortening", p.displacement},
                             {"load", p.load},
                             {"raw_load", p.raw_load},
                             {"load_over_squash", p.load / squash_load},
                             {"load_over_fem_buckling", over_fem},
                             {"contacts", pairs},
                             {"overlap_over_radius", overlap_over_r}});
        peaks_csv << run.rule << "," << k + 1 << "," << p.time << "," << p.displacement << "," << p.load << ","
                  << p.raw_load << "," << p.load / squash_load << "," << over_fem << "," << pairs << ","
                  << overlap_over_r << "\n";
      }
    std::size_t rows_in_contact = 0;
    double first_contact_time = std::nan("");
    for (std::size_t i = 0; i < contacts.size(); ++i)
      if (contacts[i] > 0)
        {
          if (rows_in_contact++ == 0)
            first_contact_time = t[i];
        }
    double max_w = 0;
    for (double v : w)
      max_w = std::max(max_w, std::abs(v));
    // The largest overlap: of the history rows and of every step (the run's summary).
    const double max_overlap = std::max(max_of(overlap), run.figures.at("summary_max_overlap").get<double>());
    nlohmann::json r = run.figures;
    r.erase("summary_max_overlap");
    r.update({{"rule", run.rule},
              {"folder", run.fields_folder},
              {"history", run.history_file},
              {"final_shortening", shortening.back()},
              {"max_deflection", max_w},
              {"max_load", max_of(load)},
              {"max_smoothed_load", max_of(smooth)},
              {"peaks", peak_json},
              {"n_peaks", peaks.size()},
              {"peaks_decreasing", LoadPeaks::decreasing(peaks)},
              {"n_peaks_with_contact", contact_peaks.size()},
              {"peaks_with_contact_decreasing", contact_peaks.size() >= 2 && LoadPeaks::decreasing(contact_peaks)},
              {"max_contacts", max_of(contacts)},
              {"history_rows_with_contact", rows_in_contact},
              {"first_contact_time", json_number(first_contact_time)},
              {"history_rows", contacts.size()},
              {"max_overlap", max_overlap},
              {"max_overlap_over_radius", max_overlap / radius}});
    if (!peaks.empty())
      {
        r["first_peak_load"] = peaks.front().load;
        r["first_peak_over_squash"] = peaks.front().load / squash_load;
        if (fem_load > 0)
          r["first_peak_over_fem_buckling"] = peaks.front().load / fem_load;
      }
    folder.message("  " + run.rule + ": " + std::to_string(peaks.size()) + " peaks" +
                      (peaks.empty() ? std::string()
                                     : ", first " + std::to_string(peaks.front().load) + " N at " +
                                         std::to_string(1e3 * peaks.front().displacement) + " mm") +
                   ", max overlap " + std::to_string(max_overlap / radius) + " r, run time " +
                   std::to_string(run.figures.at("wall_s").get<double>()) + " s");
    return r;
  }

  nlohmann::json DynamicBucklingReport::produce(dsem::RunFolder &folder) const
  {
    const dsem::Stopwatch report_start;
    auto base = read_scene(options_.scene_file, options_.overrides, {});
    const dsem::Model &model = base->model();
    // The solid cross-section normal to the load: the box's, less the voids' (a tube's bore;
    // voids are taken not to overlap).
    const dsem::Geometry &g = model.geometry;
    double area = g.size[1] * g.size[2];
    for (const dsem::Region &v : g.voids)
      {
        double cut = 1;
        for (int d = 1; d < 3; ++d)
          cut *= std::max(0.0, std::min(v.upper[d], g.upper()[d]) - std::max(v.lower[d], g.origin[d]));
        area -= cut;
      }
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

    // The FEM linear buckling load of the same specimen (elastic; the onset the platen load
    // would reach without plasticity).
    double fem_load = 0;
    if (options_.fem_reference)
      {
        folder.message("FEM linear buckling of the specimen (reference)");
        auto scene = read_scene(options_.scene_file, options_.overrides, fem_overrides(model.analysis.end_time));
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
          throw dsem::RunFailure("the FEM buckling analysis of the specimen found no buckling mode");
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
    peaks_csv << "rule,peak,time,shortening,load,raw_load,load_over_squash,load_over_fem_buckling,contacts,"
                 "overlap_over_radius\n";
    nlohmann::json runs = nlohmann::json::array();
    if (existing_.empty())
      for (const std::string &rule : options_.rules)
        runs.push_back(analyse(folder, run_rule(folder, rule), squash_load, fem_load, peaks_csv));
    else
      for (const RunData &data : existing_)
        {
          folder.message("existing run, boundary rule " + data.rule + ": " +
                         std::to_string(data.figures.at("segments").size()) + " folder(s), merged history -> " +
                         data.history_file);
          write_history(folder.path(data.history_file), data.history);
          runs.push_back(analyse(folder, data, squash_load, fem_load, peaks_csv));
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
