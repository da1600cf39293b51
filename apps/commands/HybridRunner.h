// Runs a scene with modules = hybrid: the DSEM region as a sphere lattice, the rest of the body as
// deal.II finite elements, joined by the bridging overlap of subsection Coupling (coupling/).
// Static analyses only in this version: one monolithic coupled solve per load step. Writes
// history.csv, the ParaView collection hybrid.pvd (both sides, weights as fields) and the summary.
#pragma once

#include "apps/commands/SceneRunner.h"

#include <memory>

namespace coupling
{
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

  private:
    HybridRunner() = default;

    std::unique_ptr<coupling::HybridProblem> problem_;
    std::unique_ptr<coupling::HybridStaticSolver> solver_;
    double setup_seconds_ = 0;
  };
} // namespace dsemfem
