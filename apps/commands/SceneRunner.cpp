#include "apps/commands/SceneRunner.h"

#include "apps/commands/DsemRunner.h"
#include "apps/commands/FemRunner.h"
#include "apps/commands/HybridRunner.h"
#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"

namespace dsemfem
{
  void SceneRunner::restart_from(const std::string &checkpoint)
  {
    throw dsem::InputError("--restart", checkpoint, "a scene whose modules write checkpoints (DSEM explicit runs)");
  }

  std::unique_ptr<SceneRunner> SceneRunner::make(const Scene &scene)
  {
    const SceneModules &modules = scene.modules();
    if (modules.dsem && !modules.fem)
      return DsemRunner::make(scene);
    if (modules.fem && !modules.coupling)
      return FemRunner::make(scene);
    if (modules.coupling)
      return HybridRunner::make(scene);
    throw dsem::InputError("modules", modules.name, "dsem or fem (the " + modules.name + " module is not in this version yet)",
                           "scene '" + scene.file_name() + "'");
  }
} // namespace dsemfem
