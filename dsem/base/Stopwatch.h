// Wall-clock seconds since construction (or the last restart): the one timer of progress lines,
// run summaries and benchmarks.
#pragma once

#include <chrono>

namespace dsem
{
  class Stopwatch
  {
  public:
    Stopwatch() : start_(std::chrono::steady_clock::now()) {}
    void restart() { start_ = std::chrono::steady_clock::now(); }
    double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

  private:
    std::chrono::steady_clock::time_point start_;
  };
} // namespace dsem
