#include "apps/commands/DsemRunner.h"

#include "apps/scene/DsemSection.h"
#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"
#include "dsem/system/DsemSimulation.h"

#include <deal.II/base/mpi.h>

namespace dsemfem
{
  std::unique_ptr<SceneRunner> DsemRunner::make(const Scene &scene)
  {
    // The DSEM is threaded on one process; several ranks would each run the whole lattice.
    const unsigned int ranks = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
    if (ranks > 1)
      throw dsem::InputError("MPI ranks (mpirun -np)", std::to_string(ranks),
                             "1 for modules = dsem (the lattice runs threaded on one rank; OMP_NUM_THREADS sets the threads)");
    try
      {
        const dsem::DsemSettings settings = DsemSection::parse(scene.prm());
        auto simulation = std::make_unique<dsem::DsemSimulation>(scene.model(), settings);
        return std::unique_ptr<SceneRunner>(new DsemRunner(std::move(simulation)));
      }
    catch (const dsem::InputError &e)
      {
        throw e.source().empty() ? e.with_source("scene '" + scene.file_name() + "'") : e;
      }
  }

  DsemRunner::DsemRunner(std::unique_ptr<dsem::DsemSimulation> simulation) : simulation_(std::move(simulation)) {}
  DsemRunner::~DsemRunner() = default;

  void DsemRunner::run(dsem::RunFolder &folder, nlohmann::json &summary) { simulation_->run(folder, summary); }

  void DsemRunner::restart_from(const std::string &checkpoint) { simulation_->restart_from(checkpoint); }
} // namespace dsemfem
