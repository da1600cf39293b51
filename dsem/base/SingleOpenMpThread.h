// Runs a scope with one OpenMP thread, restoring the previous count at its end. Used around
// CHOLMOD's supernodal factorisations and solves: they open an OpenMP region per supernode
// (thousands per factorisation), whose idle worker spins on the core that OpenBLAS's own
// threads need. Measured on the 7-layer cantilever (17 787 unknowns, 3 Newton iterations):
// 4.75 s with two OpenMP threads against 1.56 s with one; the BLAS keeps its threads either way.
#pragma once

#include <omp.h>

namespace dsem
{
  class SingleOpenMpThread
  {
  public:
    SingleOpenMpThread() : previous_(omp_get_max_threads()) { omp_set_num_threads(1); }
    ~SingleOpenMpThread() { omp_set_num_threads(previous_); }
    SingleOpenMpThread(const SingleOpenMpThread &) = delete;
    SingleOpenMpThread &operator=(const SingleOpenMpThread &) = delete;

  private:
    int previous_;
  };
} // namespace dsem
