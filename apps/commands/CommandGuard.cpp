#include "apps/commands/CommandGuard.h"

#include "dsem/base/ExitCode.h"
#include "dsem/base/InputError.h"
#include "dsem/base/RunFailure.h"

#include <deal.II/base/exceptions.h>
#include <deal.II/base/mpi.h>

#include <iostream>

namespace dsemfem
{
  namespace
  {
    // Bad input and failed runs are the same on every MPI rank: rank 0 reports them.
    bool reports_collective_errors()
    {
      return !dealii::Utilities::MPI::job_supports_mpi() ||
             dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    }
  } // namespace

  int CommandGuard::run(const std::string &program, const std::function<int()> &command)
  {
    try
      {
        return command();
      }
    catch (const dsem::InputError &e)
      {
        if (reports_collective_errors())
          std::cerr << program << ": error: " << e.what() << "\n";
        return dsem::exit_bad_input;
      }
    catch (const dsem::RunFailure &e)
      {
        if (reports_collective_errors())
          std::cerr << program << ": run failed: " << e.what() << "\n";
        return dsem::exit_run_failed;
      }
    catch (const dealii::ExceptionBase &e)
      {
        std::cerr << program << ": internal error (deal.II): " << e.what() << "\n";
        return dsem::exit_internal_error;
      }
    catch (const std::exception &e)
      {
        std::cerr << program << ": internal error: " << e.what() << "\n";
        return dsem::exit_internal_error;
      }
  }
} // namespace dsemfem
