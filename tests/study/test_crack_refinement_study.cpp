// The crack-refinement study (dsemfem study crack-refinement) at a reduced size, end to end
// through the binary: a smaller DSEM patch, two coarse reference meshes and two lattice
// resolutions. It must show the hybrid's crack opening converging to the FEM reference with
// DSEM resolution (the error falls, and the finest one stays below the bound measured for this
// size with a small margin: docs/validation.md, section 3, "Reduced version"), write every file
// of its run folder, and refuse bad parameters with exit code 2 before a folder exists.
#include "../scene/CommandRunner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace
{
  using dsemfem_test::read_json;
  using dsemfem_test::run_dsemfem;
  using dsemfem_test::temporary_path;
  namespace fs = std::filesystem;


  const std::string reduced = "study crack-refinement --force"
                              " --set 'Hybrid/layers = 3, 5' --set 'Hybrid/compared rules = '"
                              " --set 'Hybrid/patch depth = 0.004' --set 'Hybrid/patch margin = 0.004'"
                              " --set 'Reference/cell size = 0.005' --set 'Reference/refinements = 2'";

  // Measured at this size (docs/validation.md): COD error -1.270 % at L = 0.5 mm, -0.523 % at
  // L = 0.25 mm against the reference 58.979 um (the 1.25 mm mesh is 0.099 % below it).
  constexpr double coarse_error_lower = 0.010; // the coarse error is not trivially small
  constexpr double fine_error_bound = 0.006;
} // namespace

TEST(CrackRefinementStudy, ReducedStudyConvergesToTheFemReference)
{
  const fs::path out = temporary_path("crack_refinement_reduced");
  const auto result = run_dsemfem(reduced + " --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("report: " + (out / "report.md").string()), std::string::npos) << result.output;
  for (const char *file : {"summary.json", "report.json", "report.md", "results.csv", "profiles.csv", "parameters.prm",
                           "cod_vs_spacing.png", "pareto.png", "opening_profile.png", "log.txt",
                           "scenes/hybrid_calibrated_5layers.prm"})
    EXPECT_TRUE(fs::exists(out / file)) << file;

  const nlohmann::json summary = read_json(out / "summary.json");
  const nlohmann::json report = read_json(out / "report.json");
  ASSERT_EQ(summary["series"].size(), 1u);
  const auto &series = summary["series"][0];
  EXPECT_EQ(series["rule"], "calibrated");
  const auto &runs = series["runs"];
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_DOUBLE_EQ(runs[0]["spacing_m"].get<double>(), 0.0005);
  EXPECT_DOUBLE_EQ(runs[1]["spacing_m"].get<double>(), 0.00025);
  EXPECT_GT(runs[1]["spheres"].get<unsigned long>(), 4 * runs[0]["spheres"].get<unsigned long>());

  // Convergence with DSEM resolution: the error against the reference falls with L, from a
  // first-resolution error that is not trivially small (or the test could not fail) to below the
  // measured bound at L / 2.
  const double e0 = runs[0]["error"].get<double>(), e1 = runs[1]["error"].get<double>();
  std::printf("reduced study: COD error %.4f %% at L = 0.5 mm, %.4f %% at L = 0.25 mm\n", 100 * e0, 100 * e1);
  EXPECT_TRUE(series["errors_decrease"].get<bool>());
  EXPECT_TRUE(summary["converging"].get<bool>());
  EXPECT_LT(std::abs(e1), std::abs(e0));
  EXPECT_GT(std::abs(e0), coarse_error_lower);
  EXPECT_LT(std::abs(e1), fine_error_bound);

  // The reference: three meshes, Richardson-extrapolated, close to its finest mesh, and within a
  // few per cent of LEFM (clamped grips instead of remote tension, a 3D plate).
  const auto &reference = report["reference"];
  ASSERT_EQ(reference["meshes"].size(), 3u);
  EXPECT_FALSE(reference["order"].is_null());
  EXPECT_LT(reference["finest_mesh_difference"].get<double>(), 0.01);
  EXPECT_NEAR(report["lefm"]["reference_over_lefm"].get<double>(), 1.0, 0.05);
  // Every run measured the same far-field stress and a positive opening with times.
  for (const auto &r : report["runs"])
    {
      EXPECT_GT(r["cod_m"].get<double>(), 0.0);
      EXPECT_GT(r["time_s"].get<double>(), 0.0);
      EXPECT_GT(r["far_field_stress_reached_pa"].get<double>(), 0.0);
    }
}

TEST(CrackRefinementStudy, BadParametersExitWithCode2AndWriteNothing)
{
  const fs::path out = temporary_path("crack_refinement_bad");
  fs::remove_all(out);
  const std::vector<std::pair<std::string, std::string>> cases = {
    {"--set 'Plate/Poisson ratio = 0.7'", "Plate/Poisson ratio"},
    {"--set 'Plate/crack length = 0.1'", "Plate/crack length"},
    {"--set 'Plate/thickness = 0.0015'", "Hybrid/layers"}, // L = 0.75 mm does not divide the 2 mm cells
    {"--set 'Hybrid/layers = 3, 1'", "Hybrid/layers"},
    {"--set 'Hybrid/layers = 5, 3'", "Hybrid/layers"},
    {"--set 'Hybrid/boundary rule = best'", "Hybrid/boundary rule"},
    {"--set 'Hybrid/compared rules = cell, none'", "Hybrid/compared rules"},
    {"--set 'Hybrid/patch margin = 0.005'", "Hybrid/patch margin"},
    {"--set 'Hybrid/overlap cells = 3'", "Hybrid/overlap cells"},
    {"--set 'Hybrid/FE cell size = 0.003'", "Hybrid/FE cell size"},
    {"--set 'Reference/cell size = 0.003'", "Reference/cell size"},
    {"--set 'Reference/refinements = 9'", "Reference/refinements"},
    {"--set 'Reference/refinements = 4'", "Reference/refinements"}, // 51 200 cells: too many
    {"--set 'Plate/no such thing = 1'", "study crack-refinement --print-parameters"},
  };
  for (const auto &[arguments, parameter] : cases)
    {
      const auto r = run_dsemfem("study crack-refinement " + arguments + " --out " + out.string());
      EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.output;
      EXPECT_NE(r.output.find(parameter), std::string::npos) << "'" << parameter << "' missing in: " << r.output;
      EXPECT_FALSE(fs::exists(out)) << "rejected parameters must not create the run folder (" << arguments << ")";
    }
  // The listing names every parameter with its range; help exits 0.
  const auto listing = run_dsemfem("study crack-refinement --print-parameters --set 'Plate/crack length = 0.04'");
  EXPECT_EQ(listing.exit_code, 0) << listing.output;
  for (const char *name : {"subsection Plate", "set crack length = 0.04", "set layers = 3, 5, 9",
                           "set boundary rule = calibrated", "subsection Reference", "a real number in (-1, 0.5)"})
    EXPECT_NE(listing.output.find(name), std::string::npos) << name;
  EXPECT_EQ(run_dsemfem("study crack-refinement --help").exit_code, 0);
  EXPECT_EQ(run_dsemfem("study no-such-study").exit_code, 2);
}
