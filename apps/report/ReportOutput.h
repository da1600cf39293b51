// Pieces every report and study writes its folder with: the scene of each run (the report's
// overrides, then the run's), numbers for JSON (NaN, "not defined", as null) and the plotting
// script run on the finished data (matplotlib through /usr/bin/python3,
// the Debian interpreter that has it).
#pragma once

#include "apps/scene/Scene.h"
#include "dsem/base/RunFailure.h"
#include "dsem/io/RunFolder.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

namespace dsemfem
{
  // The scene file read with the report's overrides, then the run's own (later ones win).
  inline std::unique_ptr<Scene> read_scene(const std::string &file, std::vector<std::string> overrides,
                                           const std::vector<std::string> &extra)
  {
    overrides.insert(overrides.end(), extra.begin(), extra.end());
    auto scene = std::make_unique<Scene>();
    scene->read(file, overrides);
    return scene;
  }

  inline nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

  // Fills a report folder: produce() writes the data and returns the summary, which is then written
  // last (summary.json marks the folder complete); when produce() throws, the folder records the
  // failure and stays without a summary.
  template <class Produce>
  nlohmann::json complete_folder(dsem::RunFolder &folder, Produce &&produce)
  {
    nlohmann::json summary;
    try
      {
        summary = produce();
      }
    catch (const std::exception &e)
      {
        folder.record_failure(e.what());
        throw;
      }
    folder.write_summary(summary);
    return summary;
  }

  // Runs scripts/SCRIPT on the folder (the script writes the PNG plots and report.md there).
  // Throws dsem::RunFailure when it fails; the numbers are already on disk then.
  inline void run_plot_script(dsem::RunFolder &folder, const std::string &script, const std::string &data_files)
  {
    const std::string command = "/usr/bin/python3 '" + std::string(DSEMFEM_SOURCE_DIR) + "/scripts/" + script + "' '" +
                                folder.directory().string() + "'";
    folder.message("plots and report.md: " + command);
    if (std::system(command.c_str()) != 0)
      throw dsem::RunFailure("the plotting script failed (" + command + "); the numbers are in " + data_files);
  }
} // namespace dsemfem
