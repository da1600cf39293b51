// The dynamic buckling report (dsemfem report dynamic-buckling) reduced to the calibrated rule and
// the first 1.6 ms (3.2 mm of platen travel at 2 m/s: the first critical load, the snap and the
// second, lower peak), end to end through the binary, with the FEM reference on a 20 x 8 x 1 mesh.
// Bounds: the measured values (docs/validation.md, dynamic buckling) with modest margins.
#include "../scene/CommandRunner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace
{
  using dsemfem_test::read_json;
  using dsemfem_test::run_dsemfem;
  using dsemfem_test::temporary_path;
  namespace fs = std::filesystem;

} // namespace

TEST(DynamicBucklingReport, FirstPeakBetweenSquashAndBucklingLoadThenLowerPeaks)
{
  const fs::path out = temporary_path("dynamic_buckling_small");
  const auto result = run_dsemfem("report dynamic-buckling --rules calibrated --set 'Analysis/end time = 1.6e-3' "
                                  "--set 'Output/field times = 6.4e-4, 1.2e-3' --set 'FEM/subdivisions = 20, 8, 1' "
                                  "--force --out " +
                                  out.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const char *file : {"summary.json", "report.json", "report.md", "peaks.csv", "load_shortening.png",
                           "displacement_time.png", "shapes_calibrated.png", "calibrated/history.csv",
                           "calibrated/fields.xdmf", "calibrated/summary.json", "fem_buckling/buckling.csv"})
    EXPECT_TRUE(fs::exists(out / file)) << file;

  const nlohmann::json report = read_json(out / "report.json");
  EXPECT_DOUBLE_EQ(report["squash_load"].get<double>(), 250e6 * 0.04 * 0.002);
  // The FEM strip on 20 x 8 x 1 Q2 cells: 22160.6 N (docs/validation.md).
  EXPECT_NEAR(report["fem_buckling"]["critical_load"].get<double>(), 22160.6, 0.002 * 22160.6);
  ASSERT_EQ(report["runs"].size(), 1u);
  const auto &run = report["runs"][0];
  EXPECT_EQ(run["rule"], "calibrated");
  // The strip yields before its elastic buckling load (squash 20 kN < 22.2 kN): the first peak
  // lies above the squash load by the hardening and below the elastic buckling load.
  ASSERT_GE(run["n_peaks"].get<int>(), 2) << run.dump(1);
  const double first = run["first_peak_load"].get<double>();
  EXPECT_GT(first, 1.0 * report["squash_load"].get<double>());
  EXPECT_LT(first, report["fem_buckling"]["critical_load"].get<double>());
  EXPECT_TRUE(run["peaks_decreasing"].get<bool>());
  EXPECT_LT(run["peaks"][1]["load"].get<double>(), 0.6 * first);
  // Buckled: the centre deflects by several thicknesses by the end.
  EXPECT_GT(run["max_deflection"].get<double>(), 2 * 0.002);
  EXPECT_LT(run["max_overlap_over_radius"].get<double>(), 0.05);
  EXPECT_LT(run["balance_error_max"].get<double>(), 1e-2);
  // Two field times were asked for: the snapshots at 0.64 and 1.2 ms are in the field file.
  std::ifstream xdmf(out / "calibrated" / "fields.xdmf");
  const std::string text((std::istreambuf_iterator<char>(xdmf)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<Time Value=\"0.00064"), std::string::npos);
  EXPECT_NE(text.find("<Time Value=\"0.0012"), std::string::npos);
}

TEST(DynamicBucklingReport, BadOptionsExitWithCode2AndWriteNothing)
{
  const fs::path out = temporary_path("dynamic_buckling_bad");
  fs::remove_all(out);
  for (const std::string &bad : {std::string("--rules calibrated,stiff"), std::string("--peak-drop 1.5"),
                                 std::string("--smoothing -1"), std::string("--load-reaction clamp"),
                                 std::string("--fem maybe"), std::string("--set 'Analysis/type = static'"),
                                 std::string("--set 'Output/field times = 1'")})
    {
      const auto result = run_dsemfem("report dynamic-buckling " + bad + " --out " + out.string());
      EXPECT_EQ(result.exit_code, 2) << bad << "\n" << result.output;
      EXPECT_FALSE(fs::exists(out)) << bad;
    }
}
