// dsemfem under mpirun: an FEM scene on two ranks writes one run folder (rank 0 alone writes the
// log, the resolved scene and the summary; the fields are collective) with the one-rank result;
// a DSEM scene, which runs threaded on one rank, is refused with exit code 2 and one message.
#include "CommandRunner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace
{
  dsemfem_test::CommandResult run_on_two_ranks(const std::string &arguments)
  {
    const std::string command = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                                "OMPI_MCA_rmaps_base_oversubscribe=1 OMP_NUM_THREADS=1 " +
                                std::string(MPIEXEC_EXECUTABLE) + " -np 2 " + std::string(DSEMFEM_BINARY) + " " +
                                arguments + " 2>&1";
    FILE *pipe = popen(command.c_str(), "r");
    std::string output;
    char buffer[4096];
    while (pipe && fgets(buffer, sizeof buffer, pipe))
      output += buffer;
    const int status = pipe ? pclose(pipe) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
  }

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

TEST(MpiRuns, DsemSceneOnTwoRanksIsRefusedOnce)
{
  const fs::path out = fs::temp_directory_path() / "dsemfem_mpi_dsem";
  fs::remove_all(out);
  const auto r = run_on_two_ranks("run " + dsemfem_test::scene_path("block_tension.prm") + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(count(r.output, "dsemfem: error"), 1u) << r.output;
  EXPECT_NE(r.output.find("mpirun -np"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}
