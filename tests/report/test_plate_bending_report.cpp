// The plate-bending report (dsemfem report plate-bending) at its reduced size, end to end through
// the binary: one coarse FEM mesh (12x12x2 Q2, on a quarter) as the reference, the calibrated 3-layer DSEM,
// compared at 1 MPa (elastic) and 4 MPa (plastic at the clamped edges). The bounds are the
// errors this size achieves (docs/validation.md, "Reduced version"), with a small margin.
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
  namespace fs = std::filesystem;


  // At 4 MPa, measured: displacements 2.34 / 1.66 / 1.12 %, force 0.42 %, plastic-zone overlap
  // 0.47. (Before the sphere strain fit had its quadratic terms: 3.5 %, 1.2 %, 0.08.)
  constexpr double plastic_displacement_bound = 0.03;
  constexpr double plastic_force_bound = 0.01;
  constexpr double plastic_overlap_bound = 0.35;

  const std::string reduced_arguments = "report plate-bending --size small --loads 1,4 "
                                        "--set 'Analysis/end time = 4' --set 'Analysis/load steps = 8' --force";
} // namespace

TEST(PlateBendingReport, ReducedVersionMeetsItsErrorBounds)
{
  const fs::path out = fs::temp_directory_path() / "dsemfem_report_plate_small";
  const auto result = run_dsemfem(reduced_arguments + " --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("report: " + (out / "report.md").string()), std::string::npos) << result.output;
  for (const char *file : {"summary.json", "report.json", "report.md", "runs.csv", "profiles.csv", "plastic_columns.csv",
                           "fem_convergence.csv", "error_vs_time.png", "profiles_1MPa.png", "plastic_zones_4MPa.png",
                           "fields/fem_12x12x2.xdmf", "fields/calibrated_3layers.xdmf"})
    EXPECT_TRUE(fs::exists(out / file)) << file;

  const nlohmann::json report = read_json(out / "report.json");
  const auto &runs = report["runs"];
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0]["method"], "fem");
  EXPECT_EQ(runs[0]["mesh"], "12x12x2");
  const auto &dsem = runs[1];
  EXPECT_EQ(dsem["variant"], "calibrated");
  EXPECT_EQ(dsem["layers"], 3);
  EXPECT_TRUE(dsem["completed"].get<bool>());
  for (const char *key : {"err_ux", "err_uy", "err_uz", "err_force", "plastic_overlap", "time_s"})
    EXPECT_TRUE(dsem.contains(key)) << key;
  ASSERT_EQ(dsem["loads"].size(), 2u);

  // Both methods carry the whole load q a^2 to the supports.
  for (const auto &run : runs)
    for (const auto &load : run["loads"])
      EXPECT_NEAR(load["reaction_z_n"].get<double>(), load["load_mpa"].get<double>() * 1e6 * 0.12 * 0.12,
                  1e-9 * 1e6 * 0.12 * 0.12 * load["load_mpa"].get<double>());

  const auto &elastic = dsem["loads"][0];
  EXPECT_DOUBLE_EQ(elastic["load_mpa"].get<double>(), 1.0);
  EXPECT_LT(elastic["err_ux"].get<double>(), 0.015);
  EXPECT_LT(elastic["err_uy"].get<double>(), 0.015);
  EXPECT_LT(elastic["err_uz"].get<double>(), 0.015);
  EXPECT_LT(elastic["err_force"].get<double>(), 0.010);
  EXPECT_TRUE(elastic["plastic_overlap"].is_null()); // neither yields at 1 MPa
  EXPECT_EQ(elastic["max_plastic_strain"].get<double>(), 0.0);

  const auto &plastic = dsem["loads"][1];
  EXPECT_DOUBLE_EQ(plastic["load_mpa"].get<double>(), 4.0);
  EXPECT_GT(plastic["max_plastic_strain"].get<double>(), 0.0);
  EXPECT_GT(runs[0]["loads"][1]["max_plastic_strain"].get<double>(), 0.0);
  EXPECT_LT(plastic["err_ux"].get<double>(), plastic_displacement_bound);
  EXPECT_LT(plastic["err_uy"].get<double>(), plastic_displacement_bound);
  EXPECT_LT(plastic["err_uz"].get<double>(), plastic_displacement_bound);
  EXPECT_LT(plastic["err_force"].get<double>(), plastic_force_bound);
  EXPECT_GT(plastic["plastic_overlap"].get<double>(), plastic_overlap_bound);

  const nlohmann::json summary = read_json(out / "summary.json");
  EXPECT_EQ(summary["best_variant"]["variant"], "calibrated");
}

TEST(PlateBendingReport, ComparisonLoadNotReachedIsBadInput)
{
  const fs::path out = fs::temp_directory_path() / "dsemfem_report_bad_load";
  fs::remove_all(out);
  const auto result = run_dsemfem("report plate-bending --size small --loads 1.3 --out " + out.string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("--loads"), std::string::npos) << result.output;
  EXPECT_NE(result.output.find("1.3 MPa"), std::string::npos) << result.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(PlateBendingReport, UnknownVariantOrMeshIsBadInput)
{
  const fs::path out = fs::temp_directory_path() / "dsemfem_report_bad_variant";
  fs::remove_all(out);
  auto result = run_dsemfem("report plate-bending --variants calibrated,magic --out " + out.string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("magic"), std::string::npos) << result.output;
  result = run_dsemfem("report plate-bending --fem-meshes 12x12 --out " + out.string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("--fem-meshes"), std::string::npos) << result.output;
  result = run_dsemfem("report plate-bending --set 'Analysis/type = dynamic' --out " + out.string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("Analysis/type"), std::string::npos) << result.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(PlateBendingReport, QuarterModelReferenceEqualsWholePlate)
{
  // The FEM reference solved on a quarter with symmetry conditions, mapped back onto the plate,
  // against the whole plate: the same section force, reaction and DSEM errors (the FEM sampled
  // at the DSEM's points on both lines, reflected in the other quadrants).
  const std::string arguments = "report plate-bending --size small --loads 1 --no-plots --force "
                                "--set 'Analysis/end time = 1' --set 'Analysis/load steps = 2' --out ";
  const fs::path quarter = fs::temp_directory_path() / "dsemfem_report_quarter";
  const fs::path whole = fs::temp_directory_path() / "dsemfem_report_whole";
  auto result = run_dsemfem(arguments + quarter.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  result = run_dsemfem(arguments + whole.string() + " --fem-whole-plate");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json q = read_json(quarter / "report.json"), w = read_json(whole / "report.json");
  EXPECT_TRUE(q["reference"]["quarter_model"].get<bool>());
  EXPECT_FALSE(w["reference"]["quarter_model"].get<bool>());
  EXPECT_LT(q["reference"]["dofs"].get<double>(), 0.35 * w["reference"]["dofs"].get<double>());
  const auto &fq = q["runs"][0]["loads"][0], &fw = w["runs"][0]["loads"][0];
  EXPECT_NEAR(fq["section_shear_n"].get<double>(), fw["section_shear_n"].get<double>(),
              1e-8 * std::abs(fw["section_shear_n"].get<double>()));
  EXPECT_NEAR(fq["reaction_z_n"].get<double>(), fw["reaction_z_n"].get<double>(), 1e-8 * fw["reaction_z_n"].get<double>());
  const auto &dq = q["runs"][1]["loads"][0], &dw = w["runs"][1]["loads"][0];
  for (const char *key : {"err_ux", "err_uy", "err_uz", "err_force"})
    EXPECT_NEAR(dq[key].get<double>(), dw[key].get<double>(), 1e-6 * dw[key].get<double>()) << key;
}
