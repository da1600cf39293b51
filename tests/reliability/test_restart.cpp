// Checkpoint and restart: running 2N steps must equal running N steps, checkpointing, restarting
// and running N more - bitwise, for an elastic and a plastic-with-breaking DSEM scene; a foreign or
// corrupt checkpoint is refused; a run that goes unstable leaves its last good state on disk.
#include "../scene/CommandRunner.h"

#include <hdf5.h>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using dsemfem_test::run_dsemfem;
using dsemfem_test::scene_path;

namespace
{
  std::vector<double> read_dataset(const fs::path &file, const std::string &name)
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    EXPECT_GE(f, 0) << file;
    const hid_t set = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    std::vector<double> v;
    if (set >= 0)
      {
        const hid_t space = H5Dget_space(set);
        hsize_t n = 0;
        H5Sget_simple_extent_dims(space, &n, nullptr);
        v.resize(n);
        H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        H5Sclose(space);
        H5Dclose(set);
      }
    H5Fclose(f);
    return v;
  }

  fs::path folder(const std::string &name)
  {
    const fs::path p = fs::temp_directory_path() / ("dsemfem_restart_" + name);
    fs::remove_all(p);
    return p;
  }

  std::string quoted(const std::string &assignment) { return " --set \"" + assignment + "\""; }

  // Runs the scene to 2T in one go and to T + restart + T, and compares the final states.
  void expect_restart_reproduces(const std::string &scene, const std::string &overrides, const std::string &T,
                                 const std::string &two_T, const std::string &name)
  {
    const fs::path full = folder(name + "_full"), first = folder(name + "_first"), second = folder(name + "_second");
    const std::string base = "run " + scene_path(scene) + " --quiet" + overrides;
    auto r = run_dsemfem(base + quoted("Analysis/end time = " + two_T) + " --out " + full.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_dsemfem(base + quoted("Analysis/end time = " + T) + " --out " + first.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_dsemfem(base + quoted("Analysis/end time = " + two_T) + " --restart " + (first / "checkpoint.h5").string() +
                    " --out " + second.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const char *dataset : {"u_x", "u_y", "u_z", "v_x", "v_y", "v_z", "scalars", "energies"})
      {
        const std::vector<double> a = read_dataset(full / "checkpoint.h5", dataset);
        const std::vector<double> b = read_dataset(second / "checkpoint.h5", dataset);
        ASSERT_FALSE(a.empty()) << dataset;
        EXPECT_EQ(a, b) << dataset << " differs after restart";
      }
    std::ifstream sa(full / "summary.json"), sb(second / "summary.json");
    const nlohmann::json ja = nlohmann::json::parse(sa), jb = nlohmann::json::parse(sb);
    nlohmann::json ea = ja["energies"], eb = jb["energies"];
    ea.erase("balance_error_max"); // a statistic of each run's own steps, not state
    eb.erase("balance_error_max");
    EXPECT_EQ(ea, eb);
    EXPECT_EQ(ja["broken_bonds"], jb["broken_bonds"]);
    EXPECT_EQ(ja["probes"], jb["probes"]);
  }
} // namespace

TEST(Restart, ElasticRunIsReproducedBitwise)
{
  expect_restart_reproduces("cantilever_vibration.prm", quoted("Analysis/time step = 1e-7"), "1e-4", "2e-4", "elastic");
}

TEST(Restart, PlasticRunWithBreakingIsReproducedBitwise)
{
  // The notched bar with J2 plasticity, pulled fast enough that bonds break on both sides of the
  // checkpoint.
  const std::string overrides = quoted("Material/plasticity = j2") + quoted("Analysis/time step = 1e-7") +
                                quoted("Boundary conditions/constraints = x- : fixed; x+ : displacement x = 2e-1 * t");
  expect_restart_reproduces("notched_bar_fracture.prm", overrides, "8.5e-5", "1.7e-4", "plastic");
  std::ifstream first(folder("check").parent_path() / "dsemfem_restart_plastic_first/summary.json");
  std::ifstream full(folder("check").parent_path() / "dsemfem_restart_plastic_full/summary.json");
  const nlohmann::json a = nlohmann::json::parse(first), b = nlohmann::json::parse(full);
  EXPECT_GT(b["broken_bonds"].get<int>(), a["broken_bonds"].get<int>()) << "no bond broke after the checkpoint";
  EXPECT_GT(b["energies"]["plastic_work"].get<double>(), 0.0);
}

TEST(Restart, ForeignOrCorruptCheckpointsAreRefused)
{
  const fs::path first = folder("refuse_first");
  ASSERT_EQ(run_dsemfem("run " + scene_path("cantilever_vibration.prm") + " --quiet" + quoted("Analysis/end time = 1e-5") +
                        " --out " + first.string())
              .exit_code,
            0);
  const fs::path out = folder("refuse_second");
  // Another material: a different scene.
  auto r = run_dsemfem("run " + scene_path("cantilever_vibration.prm") + quoted("Material/Young modulus = 100e9") +
                       " --restart " + (first / "checkpoint.h5").string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("different"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // A corrupt file.
  const fs::path corrupt = fs::temp_directory_path() / "dsemfem_corrupt_checkpoint.h5";
  std::ofstream(corrupt) << "not an HDF5 file";
  r = run_dsemfem("run " + scene_path("cantilever_vibration.prm") + " --restart " + corrupt.string() + " --out " +
                  out.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("corrupt"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Restart, UnstableRunKeepsItsLastGoodState)
{
  const fs::path out = folder("unstable");
  const auto r = run_dsemfem("run " + scene_path("cantilever_vibration.prm") + " --quiet" +
                             quoted("Analysis/time step = 3e-7") + quoted("DSEM/Dynamics/allow unstable time step = true") +
                             quoted("Output/field outputs = 2000") + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("last good state"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  // The saved state is finite.
  for (double v : read_dataset(out / "checkpoint.h5", "u_z"))
    ASSERT_TRUE(std::isfinite(v));
}

TEST(Restart, StaticFemPlasticRunIsReproduced)
{
  // The clamped plate (J2) on a coarse mesh, 12 steps of 0.5 MPa to 6 MPa: in one go, and 9 steps
  // (4.5 MPa), checkpoint, restart, 3 more. The plate yields before the checkpoint and keeps
  // yielding after it. One MPI rank and MUMPS: the same arithmetic, so the results agree to round-off.
  const fs::path full = folder("fem_full"), first = folder("fem_first"), second = folder("fem_second");
  const std::string base = "run " + scene_path("fem_clamped_plate.prm") + " --quiet" +
                           quoted("FEM/subdivisions = 8, 8, 2") + quoted("Output/field outputs = 12");
  auto r = run_dsemfem(base + " --out " + full.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_dsemfem(base + quoted("Analysis/end time = 0.75") + quoted("Analysis/load steps = 9") + " --out " +
                  first.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(first / "checkpoint.h5"));
  r = run_dsemfem(base + " --restart " + (first / "checkpoint.h5").string() + " --out " + second.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream log(second / "log.txt");
  const std::string log_text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(log_text.find("restart from"), std::string::npos) << log_text;
  for (const char *dataset : {"solution", "residual", "point_history", "scalars"})
    {
      const std::vector<double> a = read_dataset(full / "checkpoint.h5", dataset);
      const std::vector<double> b = read_dataset(second / "checkpoint.h5", dataset);
      ASSERT_EQ(a.size(), b.size()) << dataset;
      ASSERT_FALSE(a.empty()) << dataset;
      double scale = 0, difference = 0;
      for (std::size_t i = 0; i < a.size(); ++i)
        scale = std::max(scale, std::abs(a[i])), difference = std::max(difference, std::abs(a[i] - b[i]));
      EXPECT_LE(difference, 1e-12 * scale) << dataset << " differs after restart";
    }
  std::ifstream sa(full / "summary.json"), sb(second / "summary.json"), s1(first / "summary.json");
  const nlohmann::json ja = nlohmann::json::parse(sa)["results"], jb = nlohmann::json::parse(sb)["results"],
                       j1 = nlohmann::json::parse(s1)["results"];
  EXPECT_GT(j1["max_plastic_strain"].get<double>(), 0.0) << "no plasticity before the checkpoint";
  EXPECT_GT(ja["max_plastic_strain"].get<double>(), j1["max_plastic_strain"].get<double>());
  for (const char *key : {"max_plastic_strain", "elastic_energy", "plastic_dissipation"})
    EXPECT_NEAR(ja[key].get<double>(), jb[key].get<double>(), 1e-12 * std::abs(ja[key].get<double>())) << key;
  // A checkpoint between load steps of the new scene (t = 0.75 with steps of 1/7), or of another
  // mesh, is refused.
  const fs::path refused = folder("fem_refused");
  r = run_dsemfem(base + quoted("Analysis/load steps = 7") + " --restart " + (first / "checkpoint.h5").string() +
                  " --out " + refused.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("load steps"), std::string::npos) << r.output;
  r = run_dsemfem("run " + scene_path("fem_clamped_plate.prm") + quoted("FEM/subdivisions = 6, 6, 2") + " --restart " +
                  (first / "checkpoint.h5").string() + " --out " + refused.string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("different"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(refused));
}
