// Runs a scene with modules = hybrid: the DSEM region as a sphere lattice, the rest of the body as
// deal.II finite elements, joined by the bridging overlap of subsection Coupling (coupling/).
// Static analyses: one monolithic coupled solve per load step. Dynamic analyses: the explicit
// bridging-domain scheme with Coupling/subcycles lattice steps per FE step (pressures, body force,
// initial velocities, fixed supports; no region forces or moving supports in this version). Writes history.csv, the fields
// of both sides as XDMF + HDF5 (hybrid_fem.xdmf, hybrid_dsem.xdmf; weights as fields), checkpoint.h5 at every field output
// (coupling/HybridCheckpoint) and the summary.
#pragma once

#include "apps/commands/SceneRunner.h"

#include <memory>

namespace coupling
{
  class HybridDynamics;
  class HybridProblem;
  class HybridStaticSolver;
} // namespace coupling

namespace dsemfem
{
  class Scene;

  class HybridRunner : public SceneRunner
  {
  public:
    // Parses subsections FEM, DSEM and Coupling, builds both discretisations, the weights and the
    // ties and factorises the coupled stiffness: every check that can reject the scene. Throws
    // dsem::InputError.
    static std::unique_ptr<SceneRunner> make(const Scene &scene);
    ~HybridRunner() override;
    void run(dsem::RunFolder &folder, nlohmann::json &summary) override;
    // Continue from a checkpoint.h5 of an earlier run of this scene (static: at one
    // of this scene's load steps; explicit: before the end). Throws dsem::InputError.
    void restart_from(const std::string &checkpoint) override;

  private:
    HybridRunner() = default;
    void run_dynamic(dsem::RunFolder &folder, nlohmann::json &summary);

    std::unique_ptr<coupling::HybridProblem> problem_;
    std::unique_ptr<coupling::HybridStaticSolver> solver_;
    std::unique_ptr<coupling::HybridDynamics> dynamics_;
    struct Restart;
    std::unique_ptr<Restart> restart_;
    double setup_seconds_ = 0;
  };
} // namespace dsemfem
