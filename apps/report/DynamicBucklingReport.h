// `dsemfem report dynamic-buckling`: the dynamic buckling benchmark (docs/validation.md §2): the
// steel strip compressed between rigid platens at constant velocity, run with DSEM (j2,
// contact) once per boundary rule; the platen load against shortening is smoothed over a few
// wave transits and its peaks found (LoadPeaks); the first peak is set against the squash load
// sigma_y A and the FEM linear (elastic) buckling load of the same strip (the scene run as a
// FEM buckling analysis). Writes one run folder per rule, fem_buckling/, peaks.csv,
// report.json, PNG plots and report.md (scripts/plot_dynamic_buckling.py), summary.json last.
// Runs made earlier (a long crush continued by `dsemfem run --restart` in several folders) can be
// analysed instead of run: Options::existing_runs.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace dsem
{
  class RunFolder;
}

namespace dsemfem
{
  class Scene;

  class DynamicBucklingReport
  {
  public:
    struct Options
    {
      std::string scene_file;
      std::vector<std::string> overrides;                 // --set, applied to every run
      std::vector<std::string> rules{"uniform", "calibrated"}; // DSEM/boundary rule of each run
      double smoothing_window = 2e-5;  // [s] moving average of the load before peak finding
      double peak_drop = 0.1;          // a peak needs the load to fall by this x the largest smoothed load
      bool fem_reference = true;       // FEM linear buckling of the same strip
      std::string load_reaction = "platen";  // Output/reactions entry: the loading end
      std::string end_probe = "platen";      // Output/probes entry: its displacement
      std::string deflection_probe = "centre"; // Output/probes entry: the transverse deflection
      std::filesystem::path out = "runs/dynamic_buckling";
      bool force = false;
      bool plots = true;

      // Run folders of `dsemfem run` analysed instead of running their rule: one folder, or a
      // chain each continued from a checkpoint of the one before (`--restart`); the last one
      // completed. When given, these are the report's runs (rules is not used).
      struct ExistingRun
      {
        std::string rule;
        std::vector<std::filesystem::path> folders;
      };
      std::vector<ExistingRun> existing_runs;
    };

    // Checks everything (scene, rules, names, the FEM reference model) before any file is
    // written: throws dsem::InputError.
    explicit DynamicBucklingReport(const Options &options);

    // Runs and writes the report; returns the summary. Throws dsem::RunFailure when a run fails.
    nlohmann::json run();

    // A history.csv: its column names in file order and the columns by name.
    struct History
    {
      std::vector<std::string> names;
      std::map<std::string, std::vector<double>> columns;
      std::size_t n_rows() const { return columns.empty() ? 0 : columns.begin()->second.size(); }
    };

    // A restart chain's histories as one: each folder's rows up to the first time of the next;
    // and each folder's own first and last time (before the merge cut them).
    struct RestartChain
    {
      History history;
      std::vector<std::array<double, 2>> folder_times;
    };

    // Throws dsem::InputError (parameter "--existing") when a folder does not continue the one
    // before it (its first time not within the previous one's times) or has other columns.
    static RestartChain merge_restart_chain(const std::vector<std::filesystem::path> &folders);

  private:
    // One rule's dynamic run as the report analyses it.
    struct RunData
    {
      std::string rule;
      History history;
      std::string history_file;  // for the plots, relative to the report folder (or absolute)
      std::string fields_folder; // where fields.xdmf is, the same way
      nlohmann::json figures;    // spheres, radius, time_step, steps, wall_s, ... (report.json)
    };

    nlohmann::json produce(dsem::RunFolder &folder) const;
    RunData run_rule(dsem::RunFolder &folder, const std::string &rule) const;
    // Reads and checks an existing run (throws dsem::InputError).
    RunData read_existing(const Options::ExistingRun &run) const;
    // What the chain's last run folder without summary.json (stopped by hand, or failed) still
    // tells: its spheres and radius (the lattice rebuilt from its scene.prm), its time step (from
    // its rows of the merged history, those from first_time on), the first line of failure.txt;
    // sphere_steps_per_second null.
    static nlohmann::json stopped_run_summary(const std::filesystem::path &folder, const History &merged,
                                              double first_time);
    // Peaks, contacts and figures of one run (a report.json "runs" entry); adds its peaks.csv rows.
    nlohmann::json analyse(dsem::RunFolder &folder, const RunData &run, double squash_load, double fem_load,
                           std::ostream &peaks_csv) const;
    // The checks every dynamic run's scene must pass (DSEM, dynamic, the probes and reaction).
    void check_run_scene(const Scene &scene, const std::string &source) const;
    // Scene overrides that turn the dynamic scene into the FEM linear buckling analysis,
    // prestressed by the platen's displacement at reference_time (the scene's end time: a
    // platen that rests at first, as the tube's does, has moved by then).
    std::vector<std::string> fem_overrides(double reference_time) const;
    std::vector<std::string> rule_overrides(const std::string &rule) const;

    Options options_;
    std::vector<RunData> existing_; // read in the constructor, so that bad folders write nothing
  };
} // namespace dsemfem
