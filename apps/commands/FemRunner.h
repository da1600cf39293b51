// Runs a scene with modules = fem: the whole body as deal.II finite elements (fem/), static
// (incremental Newton), explicit dynamic, or a linear buckling analysis (subsection Buckling),
// writing fields, histories, line samples and the summary into the run folder.
#pragma once

#include "apps/commands/SceneRunner.h"
#include "fem/FemSettings.h"

#include <memory>
#include <vector>

namespace fem
{
  class SolidMechanicsProblem;
  class FemPostProcessor;
  class FemCheckpoint;
  class LinearBuckling;
  class FiniteStrainOnset;
} // namespace fem

namespace dsem
{
  class CsvWriter;
}

namespace dsemfem
{
  class Scene;

  class FemRunner : public SceneRunner
  {
  public:
    // Parses subsection FEM, builds the mesh, DoFs, regions and (dynamic) the time step: every
    // check that can reject the scene. Throws dsem::InputError.
    static std::unique_ptr<SceneRunner> make(const Scene &scene);
    ~FemRunner() override;
    void run(dsem::RunFolder &folder, nlohmann::json &summary) override;
    // Static and explicit scenes (any number of ranks): continue from a checkpoint.h5 of an earlier run of
    // this scene (static: at one of this scene's load steps; explicit: with the same time step,
    // before the end). Throws dsem::InputError.
    void restart_from(const std::string &checkpoint) override;

    // One BLAS thread per MPI rank unless the user chose a number: the direct solver's dense
    // kernels are small, and threaded OpenBLAS on cores shared with other work made MUMPS
    // solves 3-8x slower in measurements (docs/fem.md). Found at run time so that no particular
    // BLAS is linked.
    static void limit_blas_threads();

  private:
    FemRunner(const Scene &scene, const fem::FemSettings &settings);
    void run_static(dsem::RunFolder &folder, nlohmann::json &summary);
    void run_dynamic(dsem::RunFolder &folder, nlohmann::json &summary);
    // Prestress at the reference load (history.csv rows 0 and 1, fields.xdmf), then the buckling
    // factors (buckling.csv, with the reaction forces scaled to each factor) and modes.xdmf.
    void run_buckling(dsem::RunFolder &folder, nlohmann::json &summary);
    // After run_buckling: the onset along the geometrically nonlinear path (Buckling/finite strain onset).
    void run_finite_strain_onset(dsem::RunFolder &folder, nlohmann::json &summary, double linear_factor);

    // Energies of one history row: kinetic, strain, work of loads and supports, dissipated.
    struct EnergyRow
    {
      double kinetic = 0, strain = 0, external_work = 0, dissipated = 0, balance_error = 0;
    };
    void open_outputs(dsem::RunFolder &folder, bool dynamic);
    // History row; extra: Newton iterations and cut-backs (static) or nothing (dynamic).
    void record_history(std::size_t step, double time, const EnergyRow &energy, const std::vector<double> &extra);
    // Field snapshot and line samples (needs the recovered stresses: call post_->update() first).
    void record_fields(dsem::RunFolder &folder, double time);
    void fill_results(nlohmann::json &summary) const;

    fem::FemSettings settings_;
    std::unique_ptr<fem::SolidMechanicsProblem> problem_;
    std::unique_ptr<fem::FemPostProcessor> post_;
    struct Restart;
    std::unique_ptr<Restart> restart_;
    std::unique_ptr<fem::LinearBuckling> buckling_; // only with Buckling/enabled
    std::unique_ptr<fem::FiniteStrainOnset> onset_; // only with Buckling/finite strain onset
    std::vector<unsigned int> line_ids_;
    std::vector<bool> nodal_sections_; // section plane on cell faces: also the nodal-force resultant
    double time_step_ = 0;
    double critical_time_step_ = 0;
    double setup_seconds_ = 0;
    double output_seconds_ = 0;
    bool is_root_ = true;
    std::unique_ptr<dsem::CsvWriter> history_;
    std::vector<std::unique_ptr<dsem::CsvWriter>> line_files_;
  };
} // namespace dsemfem
