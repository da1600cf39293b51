// The roofline of the elastic explicit step on this machine: measured memory bandwidth (one and
// two threads, a read-modify-write stream like the kernel's) and floating-point rates (fused
// multiply-adds, square roots, divisions on independent vectors), the step's bytes and flops
// per sphere-step (counted from the code, docs/performance.md), the two bounds, and the
// measured explicit step against the lower one.
#pragma once

#include "apps/bench/Benchmark.h"

namespace dsemfem
{
  class RooflineBenchmark : public Benchmark
  {
  public:
    std::string name() const override { return "roofline"; }
    std::string description() const override
    {
      return "memory bandwidth and flop rate of this machine, the elastic step's bounds, the measured step against them";
    }
    nlohmann::json run(unsigned int n_repeats) override;

    // What one undamped, unloaded explicit step of the elastic objective kernel (central bonds
    // plus volumetric cells) moves and computes per sphere, counted from the source
    // (docs/performance.md has the derivation). Per bond and per cell; the lattice has about
    // 9 bonds and 1 cell per sphere.
    static constexpr double flops_per_bond = 35, sqrt_per_bond = 1, div_per_bond = 1;
    static constexpr double flops_per_cell = 210;
    static constexpr double integrator_flops_per_sphere = 60;
    // Drift (u read/write, v read) 72, forces (u 24, f read/write 48 with its zeroing, 9 + 1 code
    // bytes) 82, kick (f 24, m 8, 1/m 8, 3 flags, v read/write 48) 91.
    static constexpr double bytes_per_sphere_step = 245;
  };
} // namespace dsemfem
