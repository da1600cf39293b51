// Pieces every report and study writes its folder with: numbers for JSON (NaN, "not defined", as
// null) and the plotting script run on the finished data (matplotlib through /usr/bin/python3,
// the Debian interpreter that has it).
#pragma once

#include "dsem/base/RunFailure.h"
#include "dsem/io/RunFolder.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

namespace dsemfem
{
  inline nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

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
