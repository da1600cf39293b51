// The FEM module's performance figures inside `dsemfem bench`: runs the fem_benchmarks program
// (apps/benchmarks/fem_benchmarks.cpp, installed next to dsemfem) for its `solvers` (tangent
// assembly and MUMPS / CG+AMG solve times against DoFs) and `explicit` (explicit step cost
// against DoFs, elastic and J2) parts, and returns their JSON. Repeats are not applied: each
// part is one measurement per size.
#pragma once

#include "apps/bench/Benchmark.h"

namespace dsemfem
{
  class FemBenchmark : public Benchmark
  {
  public:
    std::string name() const override { return "fem"; }
    std::string description() const override
    {
      return "FEM tangent assembly and linear solves against DoFs, explicit step cost (runs fem_benchmarks)";
    }
    nlohmann::json run(unsigned int n_repeats) override;
  };
} // namespace dsemfem
