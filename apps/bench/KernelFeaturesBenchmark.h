// Explicit-step throughput of the kernel with each optional feature a scene can switch on: j2
// plasticity, bond breaking, contact (and the elastic kernel measured side by side), 10^6
// spheres, one thread. The elastic state is the same in every case; the figures are the cost
// of the feature's code path.
#pragma once

#include "apps/bench/Benchmark.h"

#include <cstddef>

namespace dsemfem
{
  class KernelFeaturesBenchmark : public Benchmark
  {
  public:
    explicit KernelFeaturesBenchmark(std::size_t spheres_per_edge = 100) : n_(spheres_per_edge) {}
    std::string name() const override { return "kernel-features"; }
    std::string description() const override
    {
      return "explicit steps with j2, bond breaking, contact vs elastic, " + std::to_string(n_) + "^3 spheres, 1 thread";
    }
    nlohmann::json run(unsigned int n_repeats) override;

  private:
    std::size_t n_;
  };
} // namespace dsemfem
