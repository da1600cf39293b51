// Exit codes shared by every dsemfem program.
#pragma once

namespace dsem
{
  enum ExitCode : int
  {
    exit_success = 0,
    exit_internal_error = 1, // a bug or an unexpected system error
    exit_bad_input = 2,      // scene or command line rejected; nothing was written
    exit_run_failed = 3      // the run started but could not finish (diagnosis printed)
  };
} // namespace dsem
