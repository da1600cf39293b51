// Hybrid scenes through the dsemfem program: bad coupling input exits with code 2 naming the
// parameter and writes no run folder; data/scenes/hybrid_clamped_plate.prm runs and fills one run
// folder with both sides (hybrid_fem.xdmf and hybrid_dsem.xdmf, weights as fields) and
// summary.json, written last.
#include "tests/scene/CommandRunner.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

namespace fs = std::filesystem;
using dsemfem_test::read_text;
using dsemfem_test::run_dsemfem;
using dsemfem_test::scene_path;

namespace
{
  fs::path fresh_folder(const std::string &name)
  {
    const fs::path p = fs::temp_directory_path() / ("dsemfem_coupling_" + name);
    fs::remove_all(p);
    return p;
  }
} // namespace

TEST(CouplingScene, BadInputExitsWithCode2NamingTheParameter)
{
  struct Case
  {
    std::string set, parameter;
  };
  const std::vector<Case> cases{
    {"Coupling/dsem region = box(0.1, 0.1, 0, 0.16, 0.16, 0.006)", "Coupling/dsem region"}, // outside the plate
    {"Coupling/dsem region = box(0.036, 0.036, -0.001, 0.084, 0.084, 0.006)", "Coupling/dsem region"},
    {"Coupling/dsem region = box(0.037, 0.036, 0, 0.084, 0.084, 0.006)", "Coupling/dsem region"}, // off the cells
    {"Coupling/dsem region = x-", "Coupling/dsem region"},
    {"Coupling/overlap width = 0.003", "Coupling/overlap width"}, // narrower than one 6 mm cell
    {"Coupling/overlap width = 0.009", "Coupling/overlap width"}, // not whole cells
    {"Coupling/overlap width = 0.024", "Coupling/overlap width"}, // no core left
    {"Coupling/weight floor = 1.5", "Coupling/weight floor"},     // weights outside [0, 1]
    {"Coupling/weight floor = -0.2", "Coupling/weight floor"},
    {"FEM/subdivisions = 20, 20, 3", "FEM/subdivisions"}, // 2 mm thick cells, no multiple of L = 1.5 mm
    {"Material/plasticity = spring", "Material/plasticity"},
    {"Material/plasticity = j2\" --set \"Coupling/lattice kinematics = linearised", "Coupling/lattice kinematics"},
    {"DSEM/convention = filled", "DSEM/convention"},
  };
  for (const Case &c : cases)
    {
      const fs::path out = fresh_folder("bad");
      const auto r = run_dsemfem("run " + scene_path("hybrid_clamped_plate.prm") + " --set \"" + c.set +
                                 "\" --out " + out.string() + " --quiet");
      EXPECT_EQ(r.exit_code, 2) << c.set << "\n" << r.output;
      EXPECT_NE(r.output.find(c.parameter), std::string::npos) << c.set << "\n" << r.output;
      EXPECT_FALSE(fs::exists(out)) << c.set;
    }
}

TEST(CouplingScene, HybridPlateSceneFillsOneRunFolder)
{
  const fs::path out = fresh_folder("plate");
  const auto r = run_dsemfem("run " + scene_path("hybrid_clamped_plate.prm") + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_EQ(summary["method"], "hybrid");
  EXPECT_TRUE(summary["completed"].get<bool>());
  // Load balance: the supports carry the whole pressure q a^2.
  EXPECT_NEAR(summary["results"]["reaction_forces"]["total"][2].get<double>(), 1e6 * 0.12 * 0.12, 1e-6 * 14400);
  // Fields as XDMF + HDF5: the FE side's index lists its three outputs' data files, the
  // lattice's its three steps and the weights; the files it names exist.
  EXPECT_EQ(summary["outputs"]["fields"], "hybrid_fem.xdmf");
  EXPECT_EQ(summary["outputs"]["lattice_fields"], "hybrid_dsem.xdmf");
  const std::string fem_index = read_text(out / "hybrid_fem.xdmf");
  for (const char *part : {"hybrid_fem_mesh.h5", "hybrid_fem_000002.h5"})
    {
      EXPECT_NE(fem_index.find(part), std::string::npos) << part;
      EXPECT_TRUE(fs::exists(out / part)) << part;
    }
  EXPECT_NE(fem_index.find("fem_weight"), std::string::npos);
  const std::string lattice_index = read_text(out / "hybrid_dsem.xdmf");
  EXPECT_NE(lattice_index.find("hybrid_dsem.h5:/step_000002/displacement"), std::string::npos);
  EXPECT_NE(lattice_index.find("dsem_weight"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "hybrid_dsem.h5"));
  EXPECT_TRUE(fs::exists(out / "line_I.csv"));
  // summary.json is written last.
  const auto summary_time = fs::last_write_time(out / "summary.json");
  for (const auto &entry : fs::directory_iterator(out))
    EXPECT_LE(fs::last_write_time(entry.path()), summary_time) << entry.path();
}

TEST(CouplingScene, DynamicBarSceneRunsWithSubcycling)
{
  const fs::path out = fresh_folder("bar");
  const auto r = run_dsemfem("run " + scene_path("hybrid_bar_pulse.prm") + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "summary.json"));
  const auto &d = summary["dynamic"];
  std::printf("hybrid bar scene (m = %d): %d FE steps, max energy error %.3f%%, max tie violation %.1e m\n",
              d["subcycles"].get<int>(), d["fem_steps"].get<int>(), 100 * d["max_relative_energy_error"].get<double>(),
              d["max_tie_violation_m"].get<double>());
  EXPECT_EQ(d["subcycles"].get<int>(), 5);
  EXPECT_LT(d["max_relative_energy_error"].get<double>(), 0.01);
  // Ties hold to round-off of the displacement (the block moves ~1e-5 m and more here).
  EXPECT_LT(d["max_tie_violation_m"].get<double>(), 1e-18);
  EXPECT_TRUE(fs::exists(out / "hybrid_fem.xdmf"));
  EXPECT_TRUE(fs::exists(out / "hybrid_dsem.xdmf"));
  EXPECT_NE(read_text(out / "history.csv").find("tie_violation"), std::string::npos);

  // Too many subcycles for the FE's stable step, a fixed step, and region forces are refused.
  for (const auto &[set, parameter] : std::vector<std::pair<std::string, std::string>>{
         {"Coupling/subcycles = 20", "Coupling/subcycles"},
         {"Analysis/time step = 1e-8", "Analysis/time step"},
         {"Loads/forces = x- : 1, 0, 0", "Loads/forces"}})
    {
      const fs::path bad = fresh_folder("bar_bad");
      const auto b = run_dsemfem("run " + scene_path("hybrid_bar_pulse.prm") + " --set \"" + set + "\" --out " +
                                 bad.string() + " --quiet");
      EXPECT_EQ(b.exit_code, 2) << set << "\n" << b.output;
      EXPECT_NE(b.output.find(parameter), std::string::npos) << set << "\n" << b.output;
      EXPECT_FALSE(fs::exists(bad)) << set;
    }
}

TEST(CouplingScene, PatchOnAClampedEdgeKeepsTheLoadBalance)
{
  // The DSEM region reaches the clamped face x-: its core spheres there are lattice supports, and
  // their reactions are part of the total.
  const fs::path out = fresh_folder("edge");
  const auto r = run_dsemfem("run " + scene_path("hybrid_clamped_plate.prm") +
                             " --set \"Coupling/dsem region = box(0, 0.036, 0, 0.048, 0.084, 0.006)\" --out " +
                             out.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "summary.json"));
  EXPECT_NEAR(summary["results"]["reaction_forces"]["total"][2].get<double>(), 14400.0, 1e-8 * 14400);
}

TEST(CouplingScene, DynamicBarUnderSuddenPressureKeepsTheEnergyBalance)
{
  // A step pressure on the FE end x- instead of the initial velocity: kinetic + strain energy
  // must equal the work of the load.
  const fs::path out = fresh_folder("bar_pressure");
  const auto r = run_dsemfem("run " + scene_path("hybrid_bar_pulse.prm") +
                             " --set \"Initial conditions/velocity = \" --set \"Loads/pressure = x- : 1e6\" --out " +
                             out.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "summary.json"));
  const double error = summary["dynamic"]["max_relative_energy_error"].get<double>();
  const double work = summary["results"]["external_work"].get<double>();
  std::printf("hybrid bar under a step pressure (m = 5): work of the load %.4e J, max energy balance error %.3f%%\n",
              work, 100 * error);
  EXPECT_GT(work, 0.0);
  EXPECT_LT(error, 0.01);
}
