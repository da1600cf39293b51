// `dsemfem check stability SCENE [--set P=V ...] [--json FILE]`: the time-step bounds and the
// stability of the scene's model, with a verdict (exit 0: stable, 3: unstable).
#pragma once

#include <string>
#include <vector>

namespace dsemfem
{
  class CheckCommand
  {
  public:
    static int main(const std::vector<std::string> &arguments);
  };
} // namespace dsemfem
