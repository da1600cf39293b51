// `dsemfem report plate-bending [options]`: the FEM-vs-DSEM accuracy report (PlateBendingReport).
#pragma once

#include <string>
#include <vector>

namespace dsemfem
{
  class ReportCommand
  {
  public:
    // Returns the process exit code (dsem::ExitCode); throws dsem::InputError on bad arguments and
    // dsem::RunFailure when the report cannot be completed.
    static int main(const std::vector<std::string> &arguments);
  };
} // namespace dsemfem
