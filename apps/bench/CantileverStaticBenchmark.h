// Static DSEM solvers on the slender cantilever of data/scenes/cantilever_static.prm (objective,
// nu = 0.3, 9 layers, l/h = 20): Newton on the sparse tangent against dynamic relaxation, both
// to the same residual tolerance; times, agreement and the Timoshenko ratio.
#pragma once

#include "apps/bench/Benchmark.h"

namespace dsemfem
{
  class CantileverStaticBenchmark : public Benchmark
  {
  public:
    std::string name() const override { return "cantilever-static"; }
    std::string description() const override
    {
      return "static Newton vs dynamic relaxation, 9-layer slender cantilever (13041 spheres)";
    }
    nlohmann::json run(unsigned int n_repeats) override;
  };
} // namespace dsemfem
