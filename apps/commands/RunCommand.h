// `dsemfem run SCENE [--out DIR] [--force] [--set P=V ...]` and `dsemfem run --print-parameters`.
#pragma once

#include <string>
#include <vector>

namespace dsemfem
{
  class RunCommand
  {
  public:
    // Returns the process exit code (dsem::ExitCode); throws dsem::InputError on bad arguments.
    static int main(const std::vector<std::string> &arguments);
  };
} // namespace dsemfem
