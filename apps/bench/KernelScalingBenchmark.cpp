#include "apps/bench/KernelScalingBenchmark.h"

#include "apps/bench/KernelMeasurement.h"

#include <algorithm>
#include <cstdio>

namespace dsemfem
{
  nlohmann::json KernelScalingBenchmark::run(unsigned int n_repeats)
  {
    nlohmann::json rows = nlohmann::json::array();
    for (const std::size_t edge : edges_)
      {
        KernelMeasurement measurement(edge);
        const std::size_t n = measurement.n_spheres();
        // About 10^7 sphere-steps per timing, at least 5 steps.
        const unsigned int n_steps = static_cast<unsigned int>(std::max<std::size_t>(5, 10000000 / n));
        std::vector<double> rate_1, rate_2;
        for (unsigned int r = 0; r < n_repeats; ++r)
          {
            rate_1.push_back(measurement.step_rate(1, n_steps));
            rate_2.push_back(measurement.step_rate(2, n_steps));
          }
        const double r1 = median(rate_1), r2 = median(rate_2);
        std::printf("  %9zu spheres: %6.2f M sphere-steps/s on 1 thread, %6.2f on 2 (%.2fx); %.1f bytes/sphere\n", n,
                    r1 / 1e6, r2 / 1e6, r2 / r1, measurement.bytes_per_sphere());
        std::fflush(stdout);
        rows.push_back({{"n_spheres", n},
                        {"n_bonds", measurement.n_bonds()},
                        {"steps_per_timing", n_steps},
                        {"bytes_per_sphere", measurement.bytes_per_sphere()},
                        {"sphere_steps_per_second_1_thread", rate_1},
                        {"sphere_steps_per_second_2_threads", rate_2},
                        {"median_1_thread", r1},
                        {"median_2_threads", r2},
                        {"two_thread_speedup", r2 / r1}});
      }
    return {{"repeats", n_repeats}, {"sizes", rows}};
  }
} // namespace dsemfem
