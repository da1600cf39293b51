// dsemfem under mpirun: an FEM scene on two ranks writes one run folder (rank 0 alone writes the
// log, the resolved scene and the summary; the fields are collective) with the one-rank result;
// an explicit DSEM scene runs decomposed into slabs and gives the one-rank result to 1e-12; DSEM
// features that are not distributed are refused with exit code 2 and one message.
#include "CommandRunner.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace
{
  dsemfem_test::CommandResult run_on_ranks(int ranks, const std::string &arguments)
  {
    const std::string command = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                                "OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1 " +
                                std::string(MPIEXEC_EXECUTABLE) + " -np " + std::to_string(ranks) + " " +
                                std::string(DSEMFEM_BINARY) + " " + arguments + " 2>&1";
    FILE *pipe = popen(command.c_str(), "r");
    std::string output;
    char buffer[4096];
    while (pipe && fgets(buffer, sizeof buffer, pipe))
      output += buffer;
    const int status = pipe ? pclose(pipe) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
  }

  dsemfem_test::CommandResult run_on_two_ranks(const std::string &arguments) { return run_on_ranks(2, arguments); }

  std::size_t count(const std::string &text, const std::string &what)
  {
    std::size_t n = 0;
    for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1))
      ++n;
    return n;
  }

  std::string read(const fs::path &file)
  {
    std::ifstream in(file);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  // history.csv as rows of numbers; the header into `columns` when given.
  std::vector<std::vector<double>> read_history(const fs::path &file, std::vector<std::string> *columns = nullptr)
  {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    if (columns)
      {
        std::stringstream names(line);
        std::string name;
        while (std::getline(names, name, ','))
          columns->push_back(name);
      }
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line))
      {
        std::vector<double> row;
        std::stringstream cells(line);
        std::string cell;
        while (std::getline(cells, cell, ','))
          row.push_back(std::stod(cell));
        rows.push_back(row);
      }
    return rows;
  }

  // A dataset of fields.h5 (doubles).
  std::vector<double> read_dataset(const fs::path &file, const std::string &path)
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0)
      return {};
    std::vector<double> values;
    if (H5Lexists(f, path.substr(0, path.rfind('/')).c_str(), H5P_DEFAULT) > 0 && H5Lexists(f, path.c_str(), H5P_DEFAULT) > 0)
      {
        const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
        const hid_t space = H5Dget_space(d);
        values.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
        H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
        H5Sclose(space);
        H5Dclose(d);
      }
    H5Fclose(f);
    return values;
  }

  // Largest difference of two equally shaped tables, column by column relative to the column's
  // largest magnitude (a column that is zero throughout must be zero in both). Column `absolute`
  // is compared as it is: the balance error is already relative to the run's energy scale, and
  // being a small difference of large energies its own digits are round-off (1e-8 of itself
  // when energies agree to 1e-15).
  double history_difference(const std::vector<std::vector<double>> &a, const std::vector<std::vector<double>> &b,
                            std::size_t absolute)
  {
    if (a.size() != b.size() || a.empty() || a[0].size() != b[0].size())
      return INFINITY;
    double worst = 0;
    for (std::size_t c = 0; c < a[0].size(); ++c)
      {
        double scale = 0, difference = 0;
        for (std::size_t r = 0; r < a.size(); ++r)
          {
            if (a[r].size() != a[0].size() || b[r].size() != a[0].size())
              return INFINITY;
            scale = std::max({scale, std::abs(a[r][c]), std::abs(b[r][c])});
            difference = std::max(difference, std::abs(a[r][c] - b[r][c]));
          }
        worst = std::max(worst, scale > 0 && c != absolute ? difference / scale : difference);
      }
    return worst;
  }

  double field_difference(const std::vector<double> &a, const std::vector<double> &b)
  {
    if (a.size() != b.size() || a.empty())
      return INFINITY;
    double scale = 0, difference = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      scale = std::max({scale, std::abs(a[i]), std::abs(b[i])}), difference = std::max(difference, std::abs(a[i] - b[i]));
    return scale > 0 ? difference / scale : difference;
  }

  // A run on `base` ranks (1: without mpirun, the one-rank DsemSimulation) against a run on
  // `ranks` ranks of the same scene: history, final fields and summary energies; prints the
  // measured differences.
  void expect_ranks_equal(int base, int ranks, const std::string &label, const std::string &options)
  {
    const fs::path one = fs::temp_directory_path() / ("dsemfem_mpi_dsem_" + std::to_string(base) + "_" + label),
                   many = fs::temp_directory_path() / ("dsemfem_mpi_dsem_" + std::to_string(ranks) + "_" + label);
    const std::string scene = dsemfem_test::scene_path("bar_waves_mpi.prm");
    auto r = base == 1 ? dsemfem_test::run_dsemfem("run " + scene + " " + options + " --force --quiet --out " + one.string())
                       : run_on_ranks(base, "run " + scene + " " + options + " --force --quiet --out " + one.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_on_ranks(ranks, "run " + scene + " " + options + " --force --quiet --out " + many.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto s1 = nlohmann::json::parse(read(one / "summary.json")), s2 = nlohmann::json::parse(read(many / "summary.json"));
    ASSERT_EQ(s2["dsem"]["mpi"]["ranks"], ranks);
    EXPECT_EQ(s1["n_steps"], s2["n_steps"]);
    EXPECT_GT(s1["n_steps"].get<int>(), 100);
    EXPECT_EQ(s1["time_step_used"].get<double>(), s2["time_step_used"].get<double>());
    EXPECT_EQ(s1["dsem"]["n_bonds"], s2["dsem"]["n_bonds"]);
    EXPECT_EQ(s1["dsem"]["n_cells"], s2["dsem"]["n_cells"]);
    EXPECT_EQ(s1["dsem"]["class_counts"], s2["dsem"]["class_counts"]);
    std::vector<std::string> columns;
    const auto h1 = read_history(one / "history.csv", &columns), h2 = read_history(many / "history.csv");
    const std::size_t balance = std::find(columns.begin(), columns.end(), "balance_error") - columns.begin();
    ASSERT_LT(balance, columns.size());
    ASSERT_EQ(columns.size(), 25u); // probes and reactions are there
    const double history = history_difference(h1, h2, balance);
    // The last field snapshot (the end state).
    std::string last;
    for (int step = 0; step < 1000; ++step)
      {
        char group[32];
        std::snprintf(group, sizeof group, "/step_%06d", step);
        if (read_dataset(one / "fields.h5", std::string(group) + "/displacement").empty())
          break;
        last = group;
      }
    ASSERT_FALSE(last.empty());
    double fields = 0;
    for (const char *name : {"/displacement", "/velocity", "/force", "/stress"})
      {
        const auto a = read_dataset(one / "fields.h5", last + name), b = read_dataset(many / "fields.h5", last + name);
        fields = std::max(fields, field_difference(a, b));
      }
    double energies = 0;
    for (const char *e : {"kinetic", "strain", "external_work", "peak_strain"})
      {
        const double a = s1["energies"][e], b = s2["energies"][e];
        energies = std::max(energies, std::abs(a - b) / std::max(std::abs(a), 1e-300));
      }
    std::cout << "[ measured ] " << label << ", " << ranks << " ranks against " << base << ": history.csv " << history
              << ", fields at " << last << " " << fields << ", summary energies " << energies << " (relative)"
              << std::endl;
    EXPECT_LE(history, 1e-12);
    EXPECT_LE(fields, 1e-12);
    EXPECT_LE(energies, 1e-12);
    // The run moved: waves crossed the cut (the probe at mid-length sees them).
    EXPECT_GT(std::abs(s1["probes"]["cut"][2].get<double>()), 0.0);
    EXPECT_GT(s1["energies"]["strain"].get<double>(), 0.0);
  }

  void expect_ranks_equal_one_rank(int ranks, const std::string &label, const std::string &options)
  {
    expect_ranks_equal(1, ranks, label, options);
  }
} // namespace

TEST(MpiRuns, FemSceneOnTwoRanksWritesOneRunFolderWithTheOneRankResult)
{
  const fs::path two = fs::temp_directory_path() / "dsemfem_mpi_two", one = fs::temp_directory_path() / "dsemfem_mpi_one";
  const std::string scene = dsemfem_test::scene_path("fem_simply_supported_plate.prm");
  auto r = run_on_two_ranks("run " + scene + " --force --out " + two.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, "run completed"), 1u) << r.output;
  r = dsemfem_test::run_dsemfem("run " + scene + " --force --quiet --out " + one.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(read(two / "log.txt"), "run completed"), 1u);
  EXPECT_NE(read(two / "log.txt").find("2 MPI rank(s)"), std::string::npos);
  EXPECT_TRUE(fs::exists(two / "fields.xdmf"));
  const auto a = nlohmann::json::parse(read(two / "summary.json"))["results"];
  const auto b = nlohmann::json::parse(read(one / "summary.json"))["results"];
  const double w2 = a["probes_mean_displacement"]["centre"][2], w1 = b["probes_mean_displacement"]["centre"][2];
  EXPECT_NEAR(w2, w1, 1e-8 * std::abs(w1));
  EXPECT_EQ(nlohmann::json::parse(read(two / "summary.json"))["fem"]["mpi_ranks"], 2);
}

TEST(MpiRuns, DsemStaticSceneOnTwoRanksIsRefusedOnce)
{
  const fs::path out = fs::temp_directory_path() / "dsemfem_mpi_dsem";
  fs::remove_all(out);
  const auto r = run_on_two_ranks("run " + dsemfem_test::scene_path("block_tension.prm") + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(count(r.output, "dsemfem: error"), 1u) << r.output;
  EXPECT_NE(r.output.find("mpirun -np"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("one MPI rank only"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(MpiRuns, DsemDynamicSceneOnTwoRanksEqualsOneRank)
{
  // Objective springs at nu = 0.3 (volumetric cells), undamped: the scene as it is.
  expect_ranks_equal_one_rank(2, "objective_nu03", "");
  // From rest under loads that ramp from zero: no load work is counted after the first step, which
  // the instability check must not take for an energy blow-up (on one rank or on two).
  expect_ranks_equal_one_rank(2, "from_rest", "--set 'Initial conditions/velocity = '");
}

TEST(MpiRuns, DsemTangentialCellsClassicSpringsAndDampingOnTwoRanksEqualOneRank)
{
  // Tangential cell terms (nu = 0.2) with the uniform rule (their coefficients next to the cut
  // depend on the cells beyond the ghost plane) and Rayleigh damping; classic springs.
  // Cundall damping, also between 2 and 3 ranks.
  expect_ranks_equal_one_rank(2, "objective_nu02_uniform_rayleigh",
                              "--set 'Material/Poisson ratio = 0.2' --set 'DSEM/boundary rule = uniform' "
                              "--set 'DSEM/Dynamics/damping = rayleigh' --set 'DSEM/Dynamics/rayleigh alpha = 2e4' "
                              "--set 'DSEM/Dynamics/rayleigh beta = 2e-9'");
  expect_ranks_equal_one_rank(2, "classic_nu02", "--set 'Material/Poisson ratio = 0.2' --set 'DSEM/stiffness model = classic'");
  expect_ranks_equal_one_rank(2, "cundall", "--set 'DSEM/Dynamics/damping = cundall' --set 'DSEM/Dynamics/cundall alpha = 0.1'");
  expect_ranks_equal(2, 3, "cundall", "--set 'DSEM/Dynamics/damping = cundall' --set 'DSEM/Dynamics/cundall alpha = 0.1'");
  // (Adaptive damping is not compared: its coefficient divides by velocities that are round-off
  // in the still parts of the bar, so even one rank's run changes by 8% in its kinetic energy
  // between 1 and 2 OpenMP threads.)
}

TEST(MpiRuns, DsemSeedAndCalibratedRulesOnTwoRanksEqualOneRank)
{
  // The refinements of DsemSystem on slabs: seed class factors (sphere classes next to the cut),
  // calibrated in-plane factors per layer of the thinnest direction (y here, 7 layers).
  expect_ranks_equal_one_rank(2, "seed", "--set 'DSEM/boundary rule = seed'");
  expect_ranks_equal_one_rank(2, "calibrated", "--set 'DSEM/boundary rule = calibrated'");
}

TEST(MpiRuns, DsemCracksAndStiffnessRegionsOnTwoRanksEqualOneRank)
{
  // Cracks: a slit along the bar through the cut plane, and a crack across the bar between the
  // planes at z = 0.030 and 0.031 (next to the cut between ranks at 0.030).
  expect_ranks_equal_one_rank(2, "cracks",
                              "--set 'Geometry/cracks = slit(0.002, 0.0035, 0.005, 0.0035); "
                              "rectangle(0.0035, 0.003, 0.0305, 0, 0, 1, 1, 0, 0, 0.002, 0.002)'");
  expect_ranks_equal_one_rank(2, "stiffness_regions",
                              "--set 'Material/stiffness regions = box(0, 0, 0.02, 0.007, 0.003, 0.04) : 3; "
                              "box(0, 0, 0.029, 0.007, 0.006, 0.031) : 0.5'");
}

TEST(MpiRuns, DsemDynamicSceneOnThreeRanksAndAlongYEqualsOneRank)
{
  // A middle rank with two neighbours; and a bar along y (slabs of y planes, not contiguous in
  // memory).
  expect_ranks_equal_one_rank(3, "objective_nu03", "");
  expect_ranks_equal_one_rank(2, "along_y",
                              "--set 'Geometry/size = 0.004, 0.05, 0.034' "
                              "--set 'Initial conditions/velocity = box(0, 0.01, 0, 0.004, 0.02, 0.034) : 0.01, 0, -0.02' "
                              "--set 'Boundary conditions/constraints = y+ : fixed; x+ : displacement x = 2e-8*sin(2e6*t)' "
                              "--set 'Loads/pressure = y- : 50e6*min(t/2e-6, 1)' "
                              "--set 'Loads/forces = box(0, 0.024, 0, 0.004, 0.026, 0.034) : 0, 0, 200*(t < 4e-6)' "
                              "--set 'Output/probes = loaded : y-; cut : box(0, 0.025, 0, 0.004, 0.025, 0.034); "
                              "corner : point(0.004, 0.026, 0.034)' --set 'Output/reactions = clamp : y+; shaker : x+'");
}

TEST(MpiRuns, DsemFeaturesThatRunOnOneRankOnlyAreRefusedOnTwoRanks)
{
  const fs::path out = fs::temp_directory_path() / "dsemfem_mpi_dsem_refused";
  const std::string scene = dsemfem_test::scene_path("bar_waves_mpi.prm");
  // Every refused feature is checked by DistributedExplicit.RefusesFeaturesThatAreNotDistributed
  // (one process); here the refusal through mpirun: exit code 2, one message, no run folder.
  const std::vector<std::pair<std::string, std::string>> cases{
    {"--set 'Material/plasticity = j2'", "Material/plasticity"},
    {"--restart " + (fs::temp_directory_path() / "no_such_checkpoint.h5").string(), "--restart"}};
  for (const auto &[options, parameter] : cases)
    {
      fs::remove_all(out);
      const auto r = run_on_two_ranks("run " + scene + " " + options + " --out " + out.string());
      EXPECT_EQ(r.exit_code, 2) << options << "\n" << r.output;
      EXPECT_EQ(count(r.output, "dsemfem: error"), 1u) << r.output;
      EXPECT_NE(r.output.find(parameter), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("one MPI rank only"), std::string::npos) << r.output;
      EXPECT_FALSE(fs::exists(out)) << options;
    }
  // Bad input found by the ranks together: a crack inside the body too short to cut a bond.
  fs::remove_all(out);
  auto bad = run_on_two_ranks("run " + scene + " --set 'Geometry/cracks = slit(0.00345, 0.0032, 0.00355, 0.0032)' --out " + out.string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_EQ(count(bad.output, "dsemfem: error"), 1u) << bad.output;
  EXPECT_NE(bad.output.find("crosses at least one bond"), std::string::npos) << bad.output;
  // More ranks than lattice planes along the longest axis.
  fs::remove_all(out);
  const auto r = run_on_ranks(3, "run " + scene + " --set 'Geometry/size = 0.001, 0.001, 0.001' --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("MPI ranks (mpirun -np)"), std::string::npos) << r.output;
}
