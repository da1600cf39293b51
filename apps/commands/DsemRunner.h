// Runs a scene with modules = dsem: the whole body as a sphere lattice.
#pragma once

#include "apps/commands/SceneRunner.h"

#include <memory>

namespace dsem
{
  class DsemSimulation;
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
    std::unique_ptr<dsem::DsemSimulation> simulation_;
  };
} // namespace dsemfem
