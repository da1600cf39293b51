#include "apps/bench/ElasticKernelBenchmark.h"

#include "dsem/integrators/ExplicitIntegrator.h"
#include "dsem/system/DsemSystem.h"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace dsemfem
{
  nlohmann::json ElasticKernelBenchmark::run(unsigned int n_repeats)
  {
    const double L = 1e-3;
    const int n = static_cast<int>(n_);
    dsem::Model model;
    model.geometry.size = {{(n - 1) * L, (n - 1) * L, (n - 1) * L}};
    model.material.poisson_ratio = 0.3;
    model.analysis.type = dsem::Analysis::Type::dynamic;
    dsem::DsemSettings settings;
    settings.sphere_radius = 0.5 * L;
    dsem::DsemSystem system(model, settings);
    const std::size_t n_spheres = system.n_spheres();
    const double n_bonds = static_cast<double>(system.lattice().n_bonds());

    // A smooth small displacement, so that every bond and cell does real work.
    dsem::VectorField u(n_spheres), f(n_spheres);
    for (std::size_t s = 0; s < n_spheres; ++s)
      {
        const auto x = system.lattice().reference_position(s);
        u.x[s] = 1e-6 * std::sin(40 * x[1]), u.y[s] = 1e-6 * std::sin(30 * x[2]), u.z[s] = 1e-6 * std::cos(50 * x[0]);
      }
    const unsigned int n_evaluations = 10, n_steps = 10;
    std::vector<double> force_rate, step_rate, reference_rate;
    double checksum = 0;
    // The plain loop (one sphere at a time) measured side by side with the row kernel.
    dsem::InternalForce::Features reference_features;
    reference_features.reference_kernel = true;
    const dsem::InternalForce reference(system.stiffness(), reference_features);
    for (unsigned int r = 0; r < n_repeats; ++r)
      {
        auto start = std::chrono::steady_clock::now();
        for (unsigned int k = 0; k < n_evaluations; ++k)
          checksum += system.internal_force().compute(u, f);
        double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        force_rate.push_back(n_evaluations * double(n_spheres) / seconds);

        start = std::chrono::steady_clock::now();
        for (unsigned int k = 0; k < n_evaluations; ++k)
          checksum += reference.compute(u, f);
        seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        reference_rate.push_back(n_evaluations * double(n_spheres) / seconds);

        dsem::ExplicitIntegrator integrator(system, 0.9 * system.time_step_bound(), dsem::Damping::none);
        integrator.initialize(0.0, u);
        start = std::chrono::steady_clock::now();
        for (unsigned int k = 0; k < n_steps; ++k)
          integrator.step();
        seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        step_rate.push_back(n_steps * double(n_spheres) / seconds);
        std::printf("  repeat %u: force evaluation %.3g sphere/s (plain loop %.3g), explicit step %.3g sphere-steps/s\n",
                    r + 1, force_rate.back(), reference_rate.back(), step_rate.back());
      }
    const double force = median(force_rate), step = median(step_rate), plain = median(reference_rate);
    std::printf("kernel-elastic: %zu spheres, %.0f bonds, %d threads; force evaluation %.4g M spheres/s "
                "(%.4g M bond-updates/s; plain loop %.4g M spheres/s, %.2fx); explicit step %.4g M sphere-steps/s "
                "(checksum %.6e)\n",
                n_spheres, n_bonds, omp_get_max_threads(), force / 1e6, force * n_bonds / n_spheres / 1e6, plain / 1e6,
                force / plain, step / 1e6, checksum);
    return {{"n_spheres", n_spheres},
            {"n_bonds", n_bonds},
            {"repeats", n_repeats},
            {"force_evaluations_spheres_per_second", force_rate},
            {"force_evaluation_spheres_per_second_median", force},
            {"plain_loop_spheres_per_second", reference_rate},
            {"plain_loop_spheres_per_second_median", plain},
            {"threads", omp_get_max_threads()},
            {"bond_updates_per_second_median", force * n_bonds / n_spheres},
            {"explicit_steps_sphere_steps_per_second", step_rate},
            {"explicit_step_sphere_steps_per_second_median", step}};
  }
} // namespace dsemfem
