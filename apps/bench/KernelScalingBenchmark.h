// Explicit-step throughput of the elastic objective kernel against the number of spheres
// (cubes of 22^3 ... 216^3, about 10^4 ... 10^7 spheres), on one and two threads, with the memory
// per sphere: where the working set leaves the caches, and what the largest lattices cost.
#pragma once

#include "apps/bench/Benchmark.h"

#include <cstddef>
#include <vector>

namespace dsemfem
{
  class KernelScalingBenchmark : public Benchmark
  {
  public:
    KernelScalingBenchmark() : edges_{22, 46, 100, 216} {}
    std::string name() const override { return "kernel-scaling"; }
    std::string description() const override
    {
      return "elastic objective kernel, explicit steps on 1 and 2 threads for 10^4 ... 10^7 spheres, bytes/sphere";
    }
    nlohmann::json run(unsigned int n_repeats) override;

  private:
    std::vector<std::size_t> edges_;
  };
} // namespace dsemfem
