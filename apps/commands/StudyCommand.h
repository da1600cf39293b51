// `dsemfem study crack-refinement [options]`: the crack-zone refinement study
// (CrackRefinementStudy).
#pragma once

#include <string>
#include <vector>

namespace dsemfem
{
  class StudyCommand
  {
  public:
    // Returns the process exit code (dsem::ExitCode); throws dsem::InputError on bad arguments or
    // parameters and dsem::RunFailure when the study cannot be completed.
    static int main(const std::vector<std::string> &arguments);
  };
} // namespace dsemfem
