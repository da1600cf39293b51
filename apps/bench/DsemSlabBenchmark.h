// Throughput of the explicit DSEM on MPI ranks (dsem::DistributedExplicitSolver): a steel bar of
// 32 x 32 x 256 spheres (objective springs, nu = 0.3, cell rule), moving, under a pressure ramp, decomposed
// along its length over the ranks dsemfem runs on; sphere-steps per second of complete steps
// (ghost exchange, forces, kick, energy sums). Run it on one and on two ranks to compare:
//   dsemfem bench dsem-slabs && mpirun -np 2 dsemfem bench dsem-slabs
// On one rank it also measures the threaded one-rank integrator (ExplicitIntegrator) on the
// same bar, which is what dsemfem run uses there.
#pragma once

#include "apps/bench/Benchmark.h"

namespace dsemfem
{
  class DsemSlabBenchmark : public Benchmark
  {
  public:
    std::string name() const override { return "dsem-slabs"; }
    std::string description() const override
    {
      return "explicit DSEM decomposed into slabs over the MPI ranks (32 x 32 x 256 spheres): sphere-steps/s";
    }
    nlohmann::json run(unsigned int n_repeats) override;
  };
} // namespace dsemfem
