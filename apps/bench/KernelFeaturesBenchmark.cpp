#include "apps/bench/KernelFeaturesBenchmark.h"

#include "apps/bench/KernelMeasurement.h"

#include <cstdio>
#include <memory>

namespace dsemfem
{
  nlohmann::json KernelFeaturesBenchmark::run(unsigned int n_repeats)
  {
    using Features = KernelMeasurement::Features;
    const std::vector<Features> cases{Features{}, Features{true, false, false}, Features{false, true, false},
                                      Features{false, false, true}, Features{true, true, true}};
    nlohmann::json rows = nlohmann::json::array();
    double elastic = 0;
    for (const Features &features : cases)
      {
        KernelMeasurement measurement(n_, features);
        const unsigned int n_steps = 5;
        std::vector<double> rates;
        for (unsigned int r = 0; r < n_repeats; ++r)
          rates.push_back(measurement.step_rate(1, n_steps));
        const double rate = median(rates);
        if (elastic == 0)
          elastic = rate;
        const double bond_rate = rate * measurement.n_bonds() / measurement.n_spheres();
        std::printf("  %-24s %6.2f M sphere-steps/s, %7.1f M bond-updates/s (%.2f of elastic); %.1f bytes/sphere\n",
                    features.name().c_str(), rate / 1e6, bond_rate / 1e6, rate / elastic,
                    measurement.bytes_per_sphere());
        std::fflush(stdout);
        rows.push_back({{"features", features.name()},
                        {"n_spheres", measurement.n_spheres()},
                        {"sphere_steps_per_second", rates},
                        {"median", rate},
                        {"bond_updates_per_second_median", bond_rate},
                        {"relative_to_elastic", rate / elastic},
                        {"bytes_per_sphere", measurement.bytes_per_sphere()}});
      }
    return {{"repeats", n_repeats}, {"threads", 1}, {"cases", rows}};
  }
} // namespace dsemfem
