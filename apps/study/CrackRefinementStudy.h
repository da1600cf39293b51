// `dsemfem study crack-refinement`: the hybrid model of the centre-cracked plate in tension
// (docs/validation.md, section 3) with its DSEM patch around the crack refined (L, L/2, L/4 by
// default) and FEM elsewhere, against a converged FEM reference of the same cracked quarter.
// The quantity of interest is the crack opening displacement (COD) at the crack centre at the
// study's far-field stress; per resolution the study reports L, spheres, FE DoFs, COD, the error
// against the reference, the wall time (dsem::Stopwatch) and the observed convergence rates, and
// writes the run folder: parameters.prm, results.csv (one row per solve), profiles.csv (opening
// along the crack face), report.json, PNG plots and report.md (scripts/plot_crack_refinement.py),
// log.txt and summary.json last.
#pragma once

#include "apps/study/CrackRefinementParameters.h"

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
  class CrackRefinementStudy
  {
  public:
    struct Options
    {
      std::vector<std::string> overrides; // --set, on the study's parameters
      std::filesystem::path out = "runs/crack_refinement";
      bool force = false;
    };

    // Reads and checks the parameters and every scene of the study before anything is written:
    // throws dsem::InputError.
    explicit CrackRefinementStudy(const Options &options);

    // Runs and writes the folder; returns the summary. Throws dsem::RunFailure when a solve fails
    // (the folder then has failure.txt and no summary.json).
    nlohmann::json run();

    const CrackRefinementParameters &parameters() const { return parameters_; }

  private:
    nlohmann::json produce(dsem::RunFolder &folder) const;

    Options options_;
    CrackRefinementParameters parameters_;
  };
} // namespace dsemfem
