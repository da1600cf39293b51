// One method's run of a scene (DSEM, FEM or hybrid). make() builds everything that can reject
// the scene (lattice, mesh, time step) before any file is written; run() writes the run folder.
#pragma once

#include "dsem/io/RunFolder.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace dsemfem
{
  class Scene;

  class SceneRunner
  {
  public:
    virtual ~SceneRunner() = default;
    // Runs the scene; fills `summary` with the results (the caller adds scene and timing data
    // and writes it last). Throws dsem::RunFailure when the run cannot finish.
    virtual void run(dsem::RunFolder &folder, nlohmann::json &summary) = 0;

    // Continue from a checkpoint written by an earlier run of the same scene (checked now; throws
    // dsem::InputError). Modules without checkpoints refuse it.
    virtual void restart_from(const std::string &checkpoint);

    // The runner for the modules the scene selects. Throws dsem::InputError.
    static std::unique_ptr<SceneRunner> make(const Scene &scene);
  };
} // namespace dsemfem
