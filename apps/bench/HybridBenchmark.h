// The hybrid coupling's two cost claims, measured side by side (docs/coupling.md):
// - static: the clamped plate of data/scenes/hybrid_clamped_plate.prm with a DSEM patch covering
//   9% of its area against the full DSEM plate at the patch's resolution (5 layers, calibrated
//   rule): run time (set-up + solve) and the deflection of the patch core's spheres;
// - dynamic: subcycling m = 5 against m = 1 on a plate whose FE part dominates the cost (160 x 160
//   Q1 cells, 37 x 37 x 7 sphere patch), an in-plane pulse: run time, energy error and the
//   lattice displacement at the end.
#pragma once

#include "apps/bench/Benchmark.h"

namespace dsemfem
{
  class HybridBenchmark : public Benchmark
  {
  public:
    std::string name() const override { return "hybrid"; }
    std::string description() const override
    {
      return "hybrid plate vs full DSEM plate (static), and subcycling m = 5 vs m = 1 (explicit)";
    }
    nlohmann::json run(unsigned int n_repeats) override;
  };
} // namespace dsemfem
