// Throughput of the elastic objective DSEM kernel (nu = 0.3: central springs + volumetric cells,
// cell rule) on a cube of 10^6 spheres: internal-force evaluations by the row kernel against the
// plain loop, and complete undamped explicit steps on one and two threads (side by side), in
// sphere-steps and bond-updates per second, with the memory per sphere.
#pragma once

#include "apps/bench/Benchmark.h"

#include <cstddef>

namespace dsemfem
{
  class ElasticKernelBenchmark : public Benchmark
  {
  public:
    explicit ElasticKernelBenchmark(std::size_t spheres_per_edge = 100) : n_(spheres_per_edge) {}
    std::string name() const override { return "kernel-elastic"; }
    std::string description() const override
    {
      return "elastic objective kernel, nu = 0.3, " + std::to_string(n_) +
             "^3 spheres: force evaluations (row kernel vs plain loop), explicit steps on 1 and 2 threads";
    }
    nlohmann::json run(unsigned int n_repeats) override;

  private:
    std::size_t n_;
  };
} // namespace dsemfem
