// Static Newton solve time of the DSEM against the number of unknowns: the slender cantilever of
// cantilever-static (data/scenes/cantilever_static.prm) at 5 ... 11 layers through its depth,
// one linear elastic Newton solve each (sparse tangent, CHOLMOD), on the threads the run has.
#pragma once

#include "apps/bench/Benchmark.h"

#include <vector>

namespace dsemfem
{
  class StaticScalingBenchmark : public Benchmark
  {
  public:
    StaticScalingBenchmark() : layers_{5, 7, 9, 11} {}
    std::string name() const override { return "static-scaling"; }
    std::string description() const override
    {
      return "static Newton solve time against unknowns, slender cantilever at 5 ... 11 layers";
    }
    nlohmann::json run(unsigned int n_repeats) override;

  private:
    std::vector<unsigned int> layers_;
  };
} // namespace dsemfem
