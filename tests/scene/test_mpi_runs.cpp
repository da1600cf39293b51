// dsemfem under mpirun: an FEM scene on two ranks writes one run folder (rank 0 alone writes the
// log, the resolved scene and the summary; the fields are collective) with the one-rank result;
// a DSEM scene, which runs threaded on one rank, is refused with exit code 2 and one message;
// FEM and hybrid checkpoints written on two ranks restart on two ranks (FEM also on one) to
// round-off, and a bad checkpoint is refused once.
#include "CheckpointDataset.h"
#include "CommandRunner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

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

namespace
{
  fs::path fresh(const std::string &name)
  {
    const fs::path p = dsemfem_test::temporary_path("dsemfem_mpi_restart_" + name);
    fs::remove_all(p);
    return p;
  }

  std::string set(const std::string &assignment) { return " --set \"" + assignment + "\""; }

  // `base + full` on two ranks in one go, and `base + first` + restart with `base + full`, also on
  // two ranks; the final checkpoints' datasets agree to `tolerance` relative. Returns the folders.
  std::array<fs::path, 3> expect_two_rank_restart(const std::string &base, const std::string &full,
                                                  const std::string &first, const std::vector<std::string> &datasets,
                                                  const std::string &name)
  {
    const std::array<fs::path, 3> f{{fresh(name + "_full"), fresh(name + "_first"), fresh(name + "_second")}};
    auto r = run_on_two_ranks(base + full + " --out " + f[0].string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    r = run_on_two_ranks(base + first + " --out " + f[1].string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    r = run_on_two_ranks(base + full + " --restart " + (f[1] / "checkpoint.h5").string() + " --out " + f[2].string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(count(read(f[2] / "log.txt"), "restart from"), 1u) << r.output;
    for (const std::string &d : datasets)
      {
        const double difference = dsemfem_test::relative_difference(
          dsemfem_test::read_checkpoint_dataset(f[0] / "checkpoint.h5", d),
          dsemfem_test::read_checkpoint_dataset(f[2] / "checkpoint.h5", d));
        EXPECT_LE(difference, 1e-12) << d << " differs after the restart on two ranks";
        std::printf("%s, two ranks, %s: relative difference after restart %.3g\n", name.c_str(), d.c_str(), difference);
      }
    return f;
  }
} // namespace

TEST(MpiRuns, StaticFemRestartOnTwoRanksIsReproduced)
{
  // The J2 clamped plate of Restart.StaticFemPlasticRunIsReproduced, coarser (and sigma_y = 180
  // MPa, so that this mesh yields before the checkpoint): 12 load steps, and
  // 9 + checkpoint + restart + 3, with yielding on both sides of the checkpoint. CG + AMG: MUMPS
  // on two ranks is not reproducible from run to run (two identical two-rank runs of the 8 x 8 x 2
  // plate differ by up to 7e-10 relative in the residual), so it could not show what a restart
  // changes; CG + AMG on a fixed number of ranks repeats its arithmetic exactly.
  const std::string base = "run " + dsemfem_test::scene_path("fem_clamped_plate.prm") + " --quiet" +
                           set("FEM/subdivisions = 4, 4, 2") + set("FEM/linear solver = cg-amg") +
                           set("Material/yield stress = 180e6") + set("Output/field outputs = 12");
  const auto f = expect_two_rank_restart(base, "", set("Analysis/end time = 0.75") + set("Analysis/load steps = 9"),
                                         {"solution", "residual", "point_history", "previous_internal_force", "scalars"},
                                         "static");
  EXPECT_GT(dsemfem_test::read_checkpoint_dataset(f[1] / "checkpoint.h5", "scalars")[2], 0.0) << "no yielding before";
  // Cell-wise storage: the two-rank checkpoint also restarts on one rank, and matches the one-rank
  // run to the solvers' tolerances (CG to 1e-10 relative on another partition).
  const fs::path one = fresh("static_one_rank"), one_full = fresh("static_one_rank_full");
  auto r = dsemfem_test::run_dsemfem(base + " --restart " + (f[1] / "checkpoint.h5").string() + " --out " + one.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = dsemfem_test::run_dsemfem(base + " --out " + one_full.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char *d : {"solution", "point_history"})
    {
      const double difference =
        dsemfem_test::relative_difference(dsemfem_test::read_checkpoint_dataset(one_full / "checkpoint.h5", d),
                                          dsemfem_test::read_checkpoint_dataset(one / "checkpoint.h5", d));
      EXPECT_LE(difference, 1e-8) << d;
      std::printf("static, two-rank checkpoint restarted on one rank, %s: relative difference to the one-rank run %.3g\n",
                  d, difference);
    }
}

TEST(MpiRuns, ExplicitFemRestartOnTwoRanksIsReproduced)
{
  // The J2 cantilever of Restart.ExplicitFemPlasticRunIsReproducedBitwise, 2 x 150 steps.
  const std::string base = "run " + dsemfem_test::scene_path("fem_cantilever_vibration.prm") + " --quiet" +
                           set("FEM/subdivisions = 10, 1, 1") + set("Analysis/time step = 2.5e-7") +
                           set("Output/field outputs = 4") + set("Material/plasticity = j2") +
                           set("Material/yield stress = 1e6") + set("Loads/forces = x+ : 0, 0, -400*t/7.5e-5");
  expect_two_rank_restart(base, set("Analysis/end time = 7.5e-5"), set("Analysis/end time = 3.75e-5"),
                          {"solution", "residual", "point_history", "velocity", "acceleration", "internal_force",
                           "external_force", "scalars", "energies", "run"},
                          "explicit");
}

TEST(MpiRuns, HybridRestartsOnTwoRanksAreReproduced)
{
  // Explicit: the bar pulse with subcycling (all explicit state on rank 0, the FE loads and the
  // output distributed), 2 x ~97 FE steps.
  const std::string bar = "run " + dsemfem_test::scene_path("hybrid_bar_pulse.prm") + " --quiet" +
                          set("Output/field outputs = 4");
  expect_two_rank_restart(bar, set("Analysis/end time = 1.2e-4"), set("Analysis/end time = 6e-5"),
                          {"u_fem", "v_fem", "u_dsem_x", "u_dsem_y", "u_dsem_z", "v_dsem_x", "v_dsem_y", "v_dsem_z",
                           "scalars", "run"},
                          "hybrid_explicit");
  // Static: the coarse hybrid clamped plate (FE distributed and stored cell-wise, lattice on rank
  // 0), elastic with the nonlinear lattice, 4 load steps of 1 MPa, and 2 + restart + 2.
  const std::string plate = "run " + dsemfem_test::scene_path("hybrid_clamped_plate.prm") + " --quiet" +
                            set("FEM/subdivisions = 10, 10, 1") + set("DSEM/layers = 3") +
                            set("Output/field outputs = 4");
  expect_two_rank_restart(plate, set("Analysis/end time = 4") + set("Analysis/load steps = 4"),
                          set("Analysis/end time = 2") + set("Analysis/load steps = 2"),
                          {"solution", "residual", "point_history", "u_dsem_x", "u_dsem_y", "u_dsem_z", "lattice_residual",
                           "scalars", "run"},
                          "hybrid_static");
}

TEST(MpiRuns, CorruptOrForeignCheckpointIsRefusedOnceOnTwoRanks)
{
  // Rank 0 reads the file; its refusal is every rank's (exit 2, one message, no run folder).
  const fs::path text = dsemfem_test::temporary_path("dsemfem_mpi_text_checkpoint.h5"), out = fresh("refused");
  std::ofstream(text) << "not an HDF5 file";
  auto r = run_on_two_ranks("run " + dsemfem_test::scene_path("fem_clamped_plate.prm") + " --restart " + text.string() +
                            " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(count(r.output, "dsemfem: error"), 1u) << r.output;
  EXPECT_NE(r.output.find("corrupt"), std::string::npos) << r.output;
  // A static FEM checkpoint for the explicit FEM scene.
  const fs::path first = fresh("refused_first");
  r = run_on_two_ranks("run " + dsemfem_test::scene_path("fem_clamped_plate.prm") + " --quiet" +
                       set("FEM/subdivisions = 4, 4, 2") + set("Analysis/load steps = 1") + " --out " + first.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_on_two_ranks("run " + dsemfem_test::scene_path("fem_cantilever_vibration.prm") + " --restart " +
                       (first / "checkpoint.h5").string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(count(r.output, "dsemfem: error"), 1u) << r.output;
  EXPECT_NE(r.output.find("FEM explicit checkpoint"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // An explicit hybrid checkpoint of one rank on two (its FE vectors are in one rank's numbering).
  const fs::path bar = fresh("refused_bar");
  const std::string scene = "run " + dsemfem_test::scene_path("hybrid_bar_pulse.prm") + " --quiet";
  r = dsemfem_test::run_dsemfem(scene + set("Analysis/end time = 1e-5") + " --out " + bar.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_on_two_ranks(scene + " --restart " + (bar / "checkpoint.h5").string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("written on 2 MPI rank(s), like this run"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}
