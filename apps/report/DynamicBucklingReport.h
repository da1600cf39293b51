// `dsemfem report dynamic-buckling`: the dynamic buckling benchmark (docs/validation.md §2): the
// steel strip compressed between rigid platens at constant velocity, run with DSEM (j2,
// contact) once per boundary rule; the platen load against shortening is smoothed over a few
// wave transits and its peaks found (LoadPeaks); the first peak is set against the squash load
// sigma_y A and the FEM linear (elastic) buckling load of the same strip (the scene run as a
// FEM buckling analysis). Writes one run folder per rule, fem_buckling/, peaks.csv,
// report.json, PNG plots and report.md (scripts/plot_dynamic_buckling.py), summary.json last.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace dsem
{
  class RunFolder;
}

namespace dsemfem
{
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
    };

    // Checks everything (scene, rules, names, the FEM reference model) before any file is
    // written: throws dsem::InputError.
    explicit DynamicBucklingReport(const Options &options);

    // Runs and writes the report; returns the summary. Throws dsem::RunFailure when a run fails.
    nlohmann::json run();

  private:
    nlohmann::json produce(dsem::RunFolder &folder) const;
    // Scene overrides that turn the dynamic scene into the FEM linear buckling analysis.
    std::vector<std::string> fem_overrides() const;
    std::vector<std::string> rule_overrides(const std::string &rule) const;

    Options options_;
  };
} // namespace dsemfem
