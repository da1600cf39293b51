// Runs a scene with modules = dsem: the whole body as a sphere lattice. Under mpirun with several
// ranks an explicit dynamic scene runs decomposed into slabs (dsem::DistributedExplicitSolver);
// scenes with features that are not distributed are refused before anything is written.
#pragma once

#include "apps/commands/SceneRunner.h"

#include <memory>

namespace dsem
{
  class DsemSimulation;
  class DistributedExplicitSolver;
}

namespace dsemfem
{
  class Scene;

  class DsemRunner : public SceneRunner
  {
  public:
    // Parses subsection DSEM and builds the lattice; throws dsem::InputError.
    static std::unique_ptr<SceneRunner> make(const Scene &scene);
    ~DsemRunner() override;
    void run(dsem::RunFolder &folder, nlohmann::json &summary) override;
    void restart_from(const std::string &checkpoint) override;

  private:
    explicit DsemRunner(std::unique_ptr<dsem::DsemSimulation> simulation);
    explicit DsemRunner(std::unique_ptr<dsem::DistributedExplicitSolver> distributed);
    std::unique_ptr<dsem::DsemSimulation> simulation_;
    std::unique_ptr<dsem::DistributedExplicitSolver> distributed_;
  };
} // namespace dsemfem
