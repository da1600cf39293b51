#include "apps/bench/ElasticKernelBenchmark.h"

#include "apps/bench/KernelMeasurement.h"
#include "dsem/base/Stopwatch.h"

#include <omp.h>

#include <cstdio>

namespace dsemfem
{
  nlohmann::json ElasticKernelBenchmark::run(unsigned int n_repeats)
  {
    KernelMeasurement measurement(n_);
    const dsem::DsemSystem &system = measurement.system();
    const std::size_t n_spheres = measurement.n_spheres();
    const double n_bonds = measurement.n_bonds();
    const dsem::VectorField &u = measurement.initial_displacement();
    dsem::VectorField f(n_spheres);
    // The plain loop (one sphere at a time) measured side by side with the row kernel.
    dsem::InternalForce::Features reference_features;
    reference_features.reference_kernel = true;
    const dsem::InternalForce reference(system.stiffness(), reference_features);
    const unsigned int n_evaluations = 10, n_steps = 10;
    std::vector<double> force_rate, plain_rate, step_rate_1, step_rate_2;
    double checksum = 0;
    omp_set_num_threads(1);
    for (unsigned int r = 0; r < n_repeats; ++r)
      {
        dsem::Stopwatch clock;
        for (unsigned int k = 0; k < n_evaluations; ++k)
          checksum += system.internal_force().compute(u, f);
        force_rate.push_back(n_evaluations * double(n_spheres) / clock.seconds());
        clock.restart();
        for (unsigned int k = 0; k < n_evaluations; ++k)
          checksum += reference.compute(u, f);
        plain_rate.push_back(n_evaluations * double(n_spheres) / clock.seconds());
        step_rate_1.push_back(measurement.step_rate(1, n_steps));
        step_rate_2.push_back(measurement.step_rate(2, n_steps));
        std::printf("  repeat %u: force evaluation %.4g M spheres/s (plain loop %.4g), explicit step %.4g M "
                    "sphere-steps/s on 1 thread, %.4g on 2\n",
                    r + 1, force_rate.back() / 1e6, plain_rate.back() / 1e6, step_rate_1.back() / 1e6,
                    step_rate_2.back() / 1e6);
      }
    const double force = median(force_rate), plain = median(plain_rate);
    const double step_1 = median(step_rate_1), step_2 = median(step_rate_2);
    std::printf("kernel-elastic: %zu spheres, %.0f bonds; force evaluation %.4g M spheres/s (%.4g M bond-updates/s; "
                "plain loop %.4g M spheres/s, %.2fx); explicit step %.4g M sphere-steps/s on 1 thread, %.4g on 2 "
                "(%.2fx); %.1f bytes/sphere (checksum %.6e)\n",
                n_spheres, n_bonds, force / 1e6, force * n_bonds / n_spheres / 1e6, plain / 1e6, force / plain,
                step_1 / 1e6, step_2 / 1e6, step_2 / step_1, measurement.bytes_per_sphere(), checksum);
    return {{"n_spheres", n_spheres},
            {"n_bonds", n_bonds},
            {"repeats", n_repeats},
            {"bytes_per_sphere", measurement.bytes_per_sphere()},
            {"force_evaluations_spheres_per_second", force_rate},
            {"force_evaluation_spheres_per_second_median", force},
            {"bond_updates_per_second_median", force * n_bonds / n_spheres},
            {"plain_loop_spheres_per_second", plain_rate},
            {"plain_loop_spheres_per_second_median", plain},
            {"explicit_steps_1_thread_sphere_steps_per_second", step_rate_1},
            {"explicit_steps_2_threads_sphere_steps_per_second", step_rate_2},
            {"explicit_step_1_thread_median", step_1},
            {"explicit_step_2_threads_median", step_2},
            {"two_thread_speedup", step_2 / step_1}};
  }
} // namespace dsemfem
