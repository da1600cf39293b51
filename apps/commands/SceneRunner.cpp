#include "apps/commands/SceneRunner.h"

#include "apps/scene/Scene.h"
#include "dsem/base/InputError.h"

namespace dsemfem
{
  std::unique_ptr<SceneRunner> SceneRunner::make(const Scene &scene)
  {
    throw dsem::InputError("modules", scene.modules().name, "a module built into this version (none yet)",
                           "scene '" + scene.file_name() + "'");
  }
} // namespace dsemfem
