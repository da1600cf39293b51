// `dsemfem bench [NAME ...] [--repeat N] [--out DIR] [--list]`: runs performance benchmarks,
// prints their figures and writes DIR/bench_NAME.json.
#pragma once

#include <string>
#include <vector>

namespace dsemfem
{
  class BenchCommand
  {
  public:
    static int main(const std::vector<std::string> &arguments);
  };
} // namespace dsemfem
