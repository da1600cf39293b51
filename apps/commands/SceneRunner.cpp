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
    throw dsem::InputError("--restart", checkpoint, "a scene whose modules write checkpoints (DSEM explicit runs, FEM and hybrid runs)");
  }

  std::unique_ptr<SceneRunner> SceneRunner::make(const Scene &scene)
  {
    const SceneModules &modules = scene.modules();
    // Only the FEM runner does linear buckling; elsewhere the subsection would be ignored silently.
    if (scene.prm().get_bool({"Buckling"}, "enabled") && !(modules.fem && !modules.dsem && !modules.coupling))
      throw dsem::InputError("Buckling/enabled", "true", "false unless modules = fem (linear buckling is an FEM analysis)",
                             "scene '" + scene.file_name() + "'");
    if (scene.prm().get_bool({"Buckling"}, "finite strain onset") && !scene.prm().get_bool({"Buckling"}, "enabled"))
      throw dsem::InputError("Buckling/finite strain onset", "true",
                             "false unless Buckling/enabled = true (it starts from the linear analysis)",
                             "scene '" + scene.file_name() + "'");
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
