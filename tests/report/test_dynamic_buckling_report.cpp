// The dynamic buckling report (dsemfem report dynamic-buckling) reduced to the calibrated rule and
// the first 1.6 ms (3.2 mm of platen travel at 2 m/s: the first critical load, the snap and the
// second, lower peak), end to end through the binary, with the FEM reference on a 20 x 8 x 1 mesh.
// Bounds: the measured values (docs/validation.md, dynamic buckling) with modest margins.
#include "../scene/CommandRunner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace
{
  using dsemfem_test::csv_column;
  using dsemfem_test::read_json;
  using dsemfem_test::read_text;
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
  // No fold closes within 3.2 mm: no peak is carried with self-contact.
  for (const auto &peak : run["peaks"])
    EXPECT_EQ(peak["contacts"].get<double>(), 0.0);
  EXPECT_EQ(run["n_peaks_with_contact"].get<int>(), 0);
  EXPECT_FALSE(run["peaks_with_contact_decreasing"].get<bool>());
  EXPECT_LT(run["balance_error_max"].get<double>(), 1e-2);
  // The energy check takes back few j2 returns (2.6% measured on 2026-12-22; with the free-face
  // plane stress on this calibrated strip 27%, and the balance then fails, docs/dsem.md).
  const nlohmann::json summary = read_json(out / "calibrated" / "summary.json");
  EXPECT_GT(summary["j2_returns"]["flowing"].get<double>(), 1e6);
  EXPECT_LT(summary["j2_returns"]["refused_fraction"].get<double>(), 0.05);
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

namespace
{
  // The strip on 2 layers (L = 2 mm, 2 142 spheres; the cell rule, calibrated needs 3): a few
  // seconds to 1.6 ms.
  const std::string coarse_strip = " -s 'DSEM/layers = 2' -s 'DSEM/boundary rule = cell' -s 'Output/field times = ' "
                                   "-s 'Output/field outputs = 2'";

} // namespace

// A run continued by `dsemfem run --restart` in a second folder, analysed with --existing, gives
// the report of the same run made in one go: the histories merged at the restart, the same peaks.
TEST(DynamicBucklingReport, ExistingRestartChainIsAnalysedAsOneRun)
{
  const fs::path first = temporary_path("dynamic_buckling_chain_a"), second = temporary_path("dynamic_buckling_chain_b"),
                 whole = temporary_path("dynamic_buckling_chain_whole"),
                 chain_report = temporary_path("dynamic_buckling_chain_report"),
                 whole_report = temporary_path("dynamic_buckling_whole_report");
  const std::string scene = std::string(DSEMFEM_SOURCE_DIR) + "/data/scenes/strip_dynamic_buckling.prm";
  auto result = run_dsemfem("run " + scene + coarse_strip + " -s 'Analysis/end time = 8e-4' --quiet --force -o " +
                            first.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  result = run_dsemfem("run " + scene + coarse_strip + " -s 'Analysis/end time = 1.6e-3' --quiet --force -o " +
                       second.string() + " --restart " + (first / "checkpoint.h5").string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  result = run_dsemfem("run " + scene + coarse_strip + " -s 'Analysis/end time = 1.6e-3' --quiet --force -o " +
                       whole.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;

  result = run_dsemfem("report dynamic-buckling --fem off --force --existing cell=" + first.string() + "," +
                       second.string() + " --out " + chain_report.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  result = run_dsemfem("report dynamic-buckling --fem off --force --existing cell=" + whole.string() + " --out " +
                       whole_report.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const char *file : {"report.md", "load_shortening.png", "shapes_cell.png", "history_cell.csv"})
    EXPECT_TRUE(fs::exists(chain_report / file)) << file;

  // The merged history: the first run's rows before the restart's first time, then the second's.
  const std::vector<double> t = csv_column(chain_report / "history_cell.csv", "time");
  const std::vector<double> t_first = csv_column(first / "history.csv", "time");
  const std::vector<double> t_second = csv_column(second / "history.csv", "time");
  ASSERT_FALSE(t.empty());
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_EQ(t.back(), t_second.back());
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()) && std::adjacent_find(t.begin(), t.end()) == t.end());
  const std::size_t n_before =
    std::lower_bound(t_first.begin(), t_first.end(), t_second.front()) - t_first.begin();
  EXPECT_EQ(t.size(), n_before + t_second.size());

  const nlohmann::json chain = read_json(chain_report / "report.json")["runs"][0];
  const nlohmann::json one = read_json(whole_report / "report.json")["runs"][0];
  ASSERT_EQ(chain["segments"].size(), 2u);
  EXPECT_EQ(one["segments"].size(), 1u);
  // The same run up to the time step (the first run's end time sets the chain's: < 1e-3 apart).
  EXPECT_NEAR(chain["steps"].get<double>(), one["steps"].get<double>(), 1e-3 * one["steps"].get<double>());
  ASSERT_GE(one["n_peaks"].get<int>(), 1) << one.dump(1);
  ASSERT_EQ(chain["n_peaks"], one["n_peaks"]);
  for (std::size_t k = 0; k < one["peaks"].size(); ++k)
    EXPECT_NEAR(chain["peaks"][k]["load"].get<double>(), one["peaks"][k]["load"].get<double>(),
                1e-3 * one["peaks"][k]["load"].get<double>())
      << k;
  EXPECT_NEAR(chain["max_deflection"].get<double>(), one["max_deflection"].get<double>(),
              1e-3 * one["max_deflection"].get<double>());
  EXPECT_TRUE(chain["wall_s_complete"].get<bool>());
  EXPECT_EQ(chain["folder"].get<std::string>(), fs::relative(second, chain_report).string());

  // Bad chains write nothing and exit with 2: the wrong order, another rule, --rules beside it,
  // the report folder inside a run.
  const fs::path bad_out = temporary_path("dynamic_buckling_chain_bad");
  fs::remove_all(bad_out);
  for (const std::string &bad : std::vector<std::string>{
         "--existing cell=" + second.string() + "," + first.string(), "--existing uniform=" + whole.string(),
        "--existing cell=" + whole.string() + " --rules cell", "--existing cell",
        "--existing cell=" + whole.string() + ",/nonexistent/run"})
    {
      result = run_dsemfem("report dynamic-buckling --fem off " + bad + " --out " + bad_out.string());
      EXPECT_EQ(result.exit_code, 2) << bad << "\n" << result.output;
      EXPECT_FALSE(fs::exists(bad_out)) << bad;
    }
  result = run_dsemfem("report dynamic-buckling --fem off --existing cell=" + whole.string() + " --out " +
                       (whole / "report").string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_FALSE(fs::exists(whole / "report"));

  // A last folder stopped before its end time (no summary.json) is analysed as far as it got, and
  // the report says so: the same peaks, the lattice and time step without its summary.
  const fs::path stopped_report = temporary_path("dynamic_buckling_chain_stopped_report");
  fs::rename(second / "summary.json", second / "summary.json.stopped");
  result = run_dsemfem("report dynamic-buckling --fem off --force --existing cell=" + first.string() + "," +
                       second.string() + " --out " + stopped_report.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const nlohmann::json stopped = read_json(stopped_report / "report.json")["runs"][0];
  EXPECT_FALSE(stopped["last_folder_completed"].get<bool>());
  EXPECT_TRUE(chain["last_folder_completed"].get<bool>());
  EXPECT_EQ(stopped["stopped_at_time"].get<double>(), t_second.back());
  EXPECT_FALSE(stopped["wall_s_complete"].get<bool>());
  EXPECT_TRUE(stopped["sphere_steps_per_second"].is_null());
  EXPECT_EQ(stopped["spheres"], one["spheres"]);
  EXPECT_EQ(stopped["radius"], one["radius"]);
  EXPECT_NEAR(stopped["time_step"].get<double>(), chain["time_step"].get<double>(),
              1e-9 * chain["time_step"].get<double>());
  ASSERT_EQ(stopped["n_peaks"], chain["n_peaks"]);
  for (std::size_t k = 0; k < chain["peaks"].size(); ++k)
    EXPECT_EQ(stopped["peaks"][k]["load"], chain["peaks"][k]["load"]) << k;
  const std::string stopped_md = read_text(stopped_report / "report.md");
  EXPECT_NE(stopped_md.find("did not reach its end time (no summary.json: stopped by hand, or still running)"), std::string::npos) << stopped_md;
  EXPECT_EQ(read_text(chain_report / "report.md").find("did not reach its end time"), std::string::npos);
}
