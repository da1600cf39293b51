// A named performance benchmark of `dsemfem bench`: prints its figures and returns them as JSON
// (medians of several repeats; the machine is noisy, so ratios are measured side by side).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace dsemfem
{
  class Benchmark
  {
  public:
    virtual ~Benchmark() = default;
    virtual std::string name() const = 0;
    virtual std::string description() const = 0;
    virtual nlohmann::json run(unsigned int n_repeats) = 0;

    // Median of a few timings.
    static double median(std::vector<double> values);
  };
} // namespace dsemfem
