// `dsemfem report plate-bending`: the project's main validation (docs/validation.md). Solves the
// clamped-plate benchmark with the FEM on a sequence of meshes (the reference and its
// convergence) and with every DSEM variant (boundary rules, stiffness models, conventions,
// plasticity models; then layer refinement), compares each with the finest FEM at the chosen
// loads and writes the report folder: runs.csv, profiles.csv, plastic_columns.csv,
// fem_convergence.csv, report.json (every run), PNG plots and report.md (by
// scripts/plot_plate_bending.py), FEM and DSEM fields (XDMF), log.txt, and summary.json last.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace dsem
{
  class RunFolder;
}

namespace dsemfem
{
  class PlateBendingBenchmark;

  class PlateBendingReport
  {
  public:
    enum class Size
    {
      small,  // one coarse FEM mesh, the best 3-layer variant (the ctest version)
      normal, // four FEM meshes to 48x48x4, every 3-layer variant, the best at 5 layers (~10 min)
      full    // five FEM meshes to 60x60x5; the best and the uniform baseline at 5, 7 and 9 layers
    };

    // A DSEM variant: a name and the scene overrides that make it.
    struct Variant
    {
      std::string name;
      std::string description;
      std::vector<std::string> overrides;
    };

    struct Options
    {
      std::string scene_file;
      std::vector<std::string> overrides;      // --set, applied to every run
      Size size = Size::normal;
      std::vector<unsigned int> layers;        // empty: the size's default
      std::vector<std::array<unsigned int, 3>> fem_meshes; // empty: the size's default
      std::vector<double> loads{1e6, 4e6, 6e6}; // comparison pressures [Pa]
      std::vector<std::string> variants;       // empty: the size's default
      std::filesystem::path out = "runs/plate_bending";
      bool force = false;
      bool plots = true;
      // Solve the FEM on a quarter with symmetry conditions when the plate is clamped on its four
      // lateral faces (the same solution at a quarter of the cost).
      bool fem_quarter = true;
      // Also the hybrid model (a DSEM patch over the central 40% of each side, 5 layers, inside
      // the FEM); default: on except at the small size.
      int hybrid = -1; // -1: by size, 0: off, 1: on
    };

    // The variants the report knows, in report order.
    static const std::vector<Variant> &all_variants();
    static Size parse_size(const std::string &text);

    // Checks everything (scene, variants, meshes, loads) before any file is written: throws
    // dsem::InputError.
    explicit PlateBendingReport(const Options &options);

    // Runs and writes the report; returns the summary. A DSEM variant that fails (no
    // equilibrium, unstable model) is recorded as failed; an FEM failure stops the report
    // (dsem::RunFailure) since nothing can be compared without the reference.
    nlohmann::json run();

  private:
    nlohmann::json produce(dsem::RunFolder &folder, const PlateBendingBenchmark &benchmark) const;
    // Scene overrides of the FEM run on a mesh (whole-plate cell counts).
    std::vector<std::string> fem_overrides(const PlateBendingBenchmark &benchmark,
                                           const std::array<unsigned int, 3> &mesh) const;

    Options options_;
    std::vector<Variant> variants_;
    std::vector<unsigned int> refinement_layers_;
    std::vector<std::string> refinement_variants_;
    bool fem_quarter_ = false; // quarter model in use
    bool hybrid_ = false;
  };
} // namespace dsemfem
