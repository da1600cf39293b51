// The FEM through the dsemfem program: bad input exits with code 2 naming the parameter and
// writes nothing; the FEM scenes run and fill their run folders; a load above collapse exits 3.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <vector>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace
{
  struct Result
  {
    int exit_code;
    std::string output;
  };

  Result dsemfem(const std::string &arguments)
  {
    const std::string command = std::string(DSEMFEM_BINARY) + " " + arguments + " --quiet 2>&1";
    FILE *pipe = popen(command.c_str(), "r");
    std::string output;
    std::array<char, 4096> buffer;
    while (pipe && fgets(buffer.data(), buffer.size(), pipe))
      output += buffer.data();
    const int status = pipe ? pclose(pipe) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
  }

  std::string scene(const std::string &name) { return std::string(DSEMFEM_SOURCE_DIR) + "/data/scenes/" + name; }

  fs::path fresh_folder(const std::string &name)
  {
    const fs::path p = fs::temp_directory_path() / ("dsemfem_fem_" + name);
    fs::remove_all(p);
    return p;
  }

  std::size_t count_lines(const fs::path &file)
  {
    std::ifstream in(file);
    std::size_t n = 0;
    std::string line;
    while (std::getline(in, line))
      ++n;
    return n;
  }

  nlohmann::json read_json(const fs::path &file)
  {
    std::ifstream in(file);
    return nlohmann::json::parse(in);
  }
} // namespace

TEST(FemScene, BadInputExitsWithCode2NamingTheParameter)
{
  const fs::path out = fresh_folder("bad");
  const std::string cantilever = scene("fem_cantilever.prm");
  const std::vector<std::pair<std::string, std::string>> cases = {
    {"--set 'FEM/degree = 3'", "FEM/degree"},
    {"--set 'FEM/subdivisions = 4, 0, 2'", "FEM/subdivisions"},
    {"--set 'FEM/subdivisions = 4, 2'", "FEM/subdivisions"},
    {"--set 'FEM/mesh distortion = 0.5'", "FEM/mesh distortion"},
    {"--set 'FEM/Rayleigh beta = -1'", "FEM/Rayleigh beta"},
    {"--set 'FEM/linear solver = gauss'", "FEM/linear solver"},
    {"--set 'FEM/mesh file = no_such_mesh.msh'", "FEM/mesh file"},
    {"--set 'FEM/sample lines = a : 0, 0, 0 -> 0.1, 0, 0'", "FEM/sample lines"},
    {"--set 'FEM/sample lines = a : 0, 0, 0 -> 0.5, 0, 0 : 11'", "FEM/sample lines"},
    {"--set 'FEM/sections = s : w = 0.05'", "FEM/sections"},
    {"--set 'FEM/sections = s : x = 0.5'", "FEM/sections"},
    {"--set 'Material/plasticity = spring'", "Material/plasticity"},
    {"--set 'Boundary conditions/constraints = box(1, 1, 1, 2, 2, 2) : fixed'", "Boundary conditions/constraints"},
    {"--set 'Output/probes = far : box(1, 1, 1, 2, 2, 2)'", "Output/probes"},
    {"--set 'Analysis/type = dynamic' --set 'Analysis/time step = 1e-3'", "Analysis/time step"},
    {"--set 'Geometry/cracks = slit(0.05, 0, 0.05, 0.001)'", "Geometry/cracks"},
    {"--set 'Geometry/voids = box(0.04, -1, -1, 0.0401, 1, 1)'", "Geometry/voids"}, // no cell centre in it
    {"--set 'Geometry/voids = box(-1, -1, -1, 1, 1, 1)'", "Geometry/voids"},        // no cell left
    {"--set 'Geometry/voids = box(0.04, -1, -1, 0.05, 1, 1)' --set 'FEM/mesh file = " + std::string(DSEMFEM_SOURCE_DIR) +
       "/tests/fem/data/two_hex_distorted.msh'",
     "Geometry/voids"}, // a mesh file has its own holes
  };
  for (const auto &[arguments, parameter] : cases)
    {
      const Result r = dsemfem("run " + cantilever + " " + arguments + " --out " + out.string());
      EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.output;
      EXPECT_NE(r.output.find(parameter), std::string::npos) << "'" << parameter << "' missing in: " << r.output;
      EXPECT_FALSE(fs::exists(out)) << "a rejected scene must not create its run folder (" << arguments << ")";
    }
}

TEST(FemScene, CantileverSceneRunsAndFillsTheRunFolder)
{
  const fs::path out = fresh_folder("cantilever");
  const Result r = dsemfem("run " + scene("fem_cantilever.prm") +
                           " --set 'FEM/subdivisions = 12, 1, 4' --set 'Analysis/load steps = 4' --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char *file : {"summary.json", "history.csv", "fields.xdmf", "fields_mesh.h5", "fields_000004.h5",
                           "line_top.csv", "scene.prm", "log.txt"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_EQ(count_lines(out / "history.csv"), 1u + 5u);
  EXPECT_EQ(count_lines(out / "line_top.csv"), 1u + 5u * 101u);
  const nlohmann::json s = read_json(out / "summary.json");
  EXPECT_TRUE(s.at("completed").get<bool>());
  EXPECT_EQ(s.at("method"), "fem");
  EXPECT_EQ(s.at("fem").at("degree"), 2);
  const double tip = s.at("results").at("reaction_forces").at("tip")[2];
  const double root = s.at("results").at("reaction_forces").at("root")[2];
  EXPECT_NEAR(root, -tip, 1e-6 * std::abs(tip));
  EXPECT_NEAR(-tip / 156.25, 1.0, 0.06) << "near the collapse load on this coarse mesh";
  EXPECT_NEAR(s.at("results").at("probes_mean_displacement").at("tip")[2].get<double>(), -0.008, 1e-12);
  EXPECT_GT(s.at("results").at("max_plastic_strain").get<double>(), 0.0);
  // Work of loads and supports = stored elastic energy + plastic dissipation: an identity of the
  // trapezoidal sums for this material, so any slack is a bookkeeping error.
  EXPECT_LT(std::abs(s.at("static").at("energy_balance_error").get<double>()), 1e-9);
  EXPECT_GT(s.at("results").at("plastic_dissipation").get<double>(), 0.5 * s.at("results").at("elastic_energy").get<double>());
  // The section resultant from nodal forces carries the tip load exactly; the quadrature one is
  // there too (coarse here: Q2 shear stresses oscillate along the cells).
  EXPECT_NEAR(s.at("results").at("section_forces_nodal").at("middle")[2].get<double>(), tip, 1e-6 * std::abs(tip));
  EXPECT_TRUE(s.at("results").at("section_forces").contains("middle"));
}

TEST(FemScene, ClampedPlateSceneReactionsBalanceThePressure)
{
  const fs::path out = fresh_folder("plate");
  const Result r = dsemfem("run " + scene("fem_clamped_plate.prm") +
                           " --set 'FEM/subdivisions = 6, 6, 2' --set 'Analysis/load steps = 2' "
                           "--set 'Analysis/end time = 0.5' --set 'Output/write fields = false' --out " +
                           out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json s = read_json(out / "summary.json");
  // 'total' is region all: every support once (the four clamp faces share their corner lines).
  const double total = s.at("results").at("reaction_forces").at("total")[2].get<double>();
  EXPECT_NEAR(total, 3e6 * 0.12 * 0.12, 1e-6 * 3e6 * 0.12 * 0.12);
  double faces = 0;
  for (const char *face : {"clamp_x0", "clamp_x1", "clamp_y0", "clamp_y1"})
    faces += s.at("results").at("reaction_forces").at(face)[2].get<double>();
  EXPECT_GT(std::abs(faces - total), 1e-3 * total) << "the corner lines are in two faces each";
  EXPECT_FALSE(fs::exists(out / "fields.xdmf"));
  EXPECT_EQ(count_lines(out / "line_I.csv"), 1u + 3u * 121u);
  EXPECT_TRUE(s.at("results").at("section_forces").contains("quarter"));
}

TEST(FemScene, VibrationSceneConservesEnergy)
{
  const fs::path out = fresh_folder("vibration");
  const Result r = dsemfem("run " + scene("fem_cantilever_vibration.prm") +
                           " --set 'Analysis/end time = 3e-3' --set 'Output/field outputs = 2' --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json s = read_json(out / "summary.json");
  const nlohmann::json &d = s.at("dynamic");
  EXPECT_LE(d.at("time_step_s").get<double>(), d.at("critical_time_step_s").get<double>());
  EXPECT_LT(d.at("max_relative_energy_error").get<double>(), 1e-3);
  EXPECT_GT(d.at("energy").at("external_work").get<double>(), 0.0);
}

TEST(FemScene, LoadAboveCollapseExitsWithCode3AndNoSummary)
{
  const fs::path out = fresh_folder("collapse");
  const Result r = dsemfem("run " + scene("fem_cantilever.prm") +
                           " --set 'Boundary conditions/constraints = x- : fixed' --set 'Loads/forces = x+ : 0, 0, -300*t'"
                           " --set 'FEM/subdivisions = 8, 1, 2' --set 'FEM/max cut-backs = 2' --out " + out.string());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("cut-backs"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "failure.txt"));
  EXPECT_GE(count_lines(out / "history.csv"), 2u) << "the converged steps stay on disk";
}

TEST(FemScene, PlateBucklingSceneWritesFactorsModesAndSummary)
{
  const fs::path out = fresh_folder("plate_buckling");
  const Result r = dsemfem("run " + scene("fem_plate_buckling.prm") + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char *file : {"summary.json", "buckling.csv", "history.csv", "fields.xdmf", "modes.xdmf",
                           "modes_mesh.h5", "modes_000001.h5", "modes_000004.h5"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_EQ(count_lines(out / "buckling.csv"), 1u + 4u);
  const nlohmann::json s = read_json(out / "summary.json");
  EXPECT_TRUE(s.at("completed").get<bool>());
  const nlohmann::json &b = s.at("buckling");
  ASSERT_EQ(b.at("factors").size(), 4u);
  // Reference load 1 MPa: factor 1 = sigma_cr in MPa; Kirchhoff 4 pi^2 D / (b^2 t) = 289.22 MPa.
  // The scene's mid-plane line supports give 0.9934 of it on 8 x 8 x 1 cells (docs/validation.md).
  const double kirchhoff = 4 * M_PI * M_PI * 200e9 * 8e-9 / (12 * 0.91) / (0.01 * 0.002) / 1e6;
  EXPECT_NEAR(b.at("factors")[0].get<double>() / kirchhoff, 1.0, 0.01);
  for (std::size_t k = 1; k < 4; ++k)
    EXPECT_GT(b.at("factors")[k].get<double>(), b.at("factors")[k - 1].get<double>());
  EXPECT_EQ(s.at("outputs").at("modes"), "modes.xdmf");
}

TEST(FemScene, StripBucklingSceneScalesThePlatenReaction)
{
  const fs::path out = fresh_folder("strip_buckling");
  const Result r = dsemfem("run " + scene("fem_strip_buckling.prm") + " --set 'Output/write fields = false' --out " +
                           out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "modes.xdmf"));
  std::ifstream csv(out / "buckling.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "mode,factor,residual,platen_fx,platen_fy,platen_fz");
  const nlohmann::json s = read_json(out / "summary.json");
  const nlohmann::json &b = s.at("buckling");
  ASSERT_EQ(b.at("factors").size(), 3u);
  // Critical load = factor x reference reaction; StripBuckling.* gets 22082.1 N on this mesh.
  const double reference = s.at("results").at("reaction_forces").at("platen")[0].get<double>();
  const double critical = b.at("critical_reaction_forces").at("platen")[0][0].get<double>();
  EXPECT_NEAR(critical, b.at("factors")[0].get<double>() * reference, 1e-9 * std::abs(critical));
  EXPECT_NEAR(-critical, 22082.1, 0.5);
  EXPECT_EQ(b.at("eigenvalue_selection"), "largest magnitude");
  EXPECT_EQ(s.at("outputs").at("modes"), "");
}

TEST(FemScene, StripBucklingSceneWithTheFiniteStrainOnset)
{
  // The strip's prebuckling path is an in-plane shortening: the nonlinear onset is the linear
  // buckling load of the same element to about the strain at the onset (1.4e-3).
  const fs::path out = fresh_folder("strip_onset");
  const Result r = dsemfem("run " + scene("fem_strip_buckling.prm") +
                           " --set 'Output/write fields = false' --set 'FEM/subdivisions = 20, 8, 1'"
                           " --set 'FEM/B-bar = false' --set 'Buckling/number of modes = 1'"
                           " --set 'Buckling/finite strain onset = true' --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream log_file(out / "log.txt");
  const std::string log((std::istreambuf_iterator<char>(log_file)), std::istreambuf_iterator<char>());
  EXPECT_NE(log.find("finite-strain onset at t ="), std::string::npos) << log;
  EXPECT_NE(log.find("tangent indefinite; onset in ["), std::string::npos) << "a progress line per equilibrium";
  const nlohmann::json s = read_json(out / "summary.json");
  const nlohmann::json &o = s.at("finite_strain_onset");
  EXPECT_NEAR(o.at("over_linear").get<double>(), 1.0, 2e-3);
  EXPECT_LT(o.at("bracket").get<double>(), 1e-2);
  const double linear = s.at("buckling").at("critical_reaction_forces").at("platen")[0][0].get<double>();
  EXPECT_NEAR(o.at("reaction_forces").at("platen")[0].get<double>() / linear, 1.0, 2e-3);
}

TEST(FemScene, TubeBucklingSceneCutsTheBoreAndBucklesTheWallsAsLongPlates)
{
  // The tube scene 304 mm long (a/b = 8 between the clamped ends): its walls buckle as long plates
  // simply supported at the corners, sigma_cr = 4 pi^2 D / (b^2 t) with b = 38 mm between the
  // walls' mid-planes (2.0029 GPa; 0.9972 of it measured, docs/validation.md). The bore's cells
  // are removed whole: 76 x 20 x 20 cells less the 76 x 18 x 18 in the void.
  const fs::path out = fresh_folder("tube_buckling");
  const Result r = dsemfem("run " + scene("fem_tube_buckling.prm") +
                           " --set 'Output/write fields = false' --set 'Geometry/size = 0.304, 0.04, 0.04'"
                           " --set 'FEM/subdivisions = 76, 20, 20' --set 'Buckling/number of modes = 2'"
                           " --set 'Output/probes = wall : point(0.152, 0.02, 0.04)' --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json s = read_json(out / "summary.json");
  const double area = 0.04 * 0.04 - 0.036 * 0.036;
  EXPECT_EQ(s.at("fem").at("cells").get<unsigned int>(), 76u * (20u * 20u - 18u * 18u));
  EXPECT_NEAR(s.at("fem").at("volume").get<double>(), 0.304 * area, 1e-12 * 0.304 * area);
  // Prestress: the platen's 0.1 mm shortening carries E A (0.1 mm / L), a little more with the
  // Poisson expansion held at the clamped ends (+0.4%).
  const double reference = -s.at("results").at("reaction_forces").at("platen")[0].get<double>();
  EXPECT_NEAR(reference / (200e9 * area * 1e-4 / 0.304), 1.0, 0.01);
  const double critical = -s.at("buckling").at("critical_reaction_forces").at("platen")[0][0].get<double>();
  const double kirchhoff = 4 * M_PI * M_PI * 200e9 / (12 * 0.91) * std::pow(0.002 / 0.038, 2);
  EXPECT_NEAR(critical / area / kirchhoff, 1.0, 0.01);
}

TEST(FemScene, BadBucklingInputExitsWithCode2)
{
  const fs::path out = fresh_folder("bad_buckling");
  const std::string plate = scene("fem_plate_buckling.prm");
  const std::vector<std::pair<std::string, std::string>> cases = {
    {"--set 'modules = dsem'", "Buckling/enabled"},
    {"--set 'Buckling/number of modes = 0'", "Buckling/number of modes"},
    {"--set 'Buckling/reference time = -1'", "Buckling/reference time"},
    {"--set 'Buckling/eigen tolerance = 0.5'", "Buckling/eigen tolerance"},
    {"--set 'Material/plasticity = j2'", "Material/plasticity"},
    {"--set 'Analysis/type = dynamic'", "Analysis/type"},
    {"--set 'Buckling/finite strain onset = true'", "Loads"}, // the plate is loaded by pressures
    {"--set 'Buckling/onset bisections = 0'", "Buckling/onset bisections"},
    {"--set 'Buckling/onset start = 0'", "Buckling/onset start"},
    {"--set 'Buckling/onset step = 2'", "Buckling/onset step"},
    {"--set 'Buckling/enabled = false' --set 'Buckling/finite strain onset = true'", "Buckling/finite strain onset"},
  };
  for (const auto &[arguments, parameter] : cases)
    {
      const Result r = dsemfem("run " + plate + " " + arguments + " --out " + out.string());
      EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.output;
      EXPECT_NE(r.output.find(parameter), std::string::npos) << "'" << parameter << "' missing in: " << r.output;
      EXPECT_FALSE(fs::exists(out)) << arguments;
    }
}
