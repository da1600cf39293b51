#include "apps/bench/DsemSlabBenchmark.h"

#include "dsem/integrators/ExplicitIntegrator.h"
#include "dsem/parallel/DistributedExplicitSolver.h"
#include "dsem/system/DsemSystem.h"

#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace dsemfem
{
  nlohmann::json DsemSlabBenchmark::run(unsigned int n_repeats)
  {
    const double L = 1e-3;
    dsem::Model model;
    model.geometry.size = {{31 * L, 31 * L, 255 * L}};
    model.analysis.type = dsem::Analysis::Type::dynamic;
    model.analysis.end_time = 1.0;
    dsem::PressureLoad pressure;
    pressure.face = dsem::Region::parse("z-");
    pressure.value.function = [](double t) { return 1e7 * std::min(t / 1e-6, 1.0); };
    model.loads.pressures.push_back(pressure);
    dsem::Constraint clamp;
    clamp.region = dsem::Region::parse("z+");
    clamp.components = {{true, true, true}};
    model.constraints.push_back(clamp);
    // Moving at the start: the instability check compares with the energy put in, which a load
    // ramping from zero leaves at zero in the first step.
    dsem::InitialVelocity moving;
    moving.region = dsem::Region::parse("all");
    moving.value = {{0, 0, 0.01}};
    model.initial_velocities.push_back(moving);
    dsem::DsemSettings settings;
    settings.sphere_radius = 0.5 * L;

    int rank = 0, n_ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &n_ranks);
    dsem::DistributedExplicitSolver solver(model, settings);
    const double n_spheres = static_cast<double>(solver.n_spheres());
    solver.initialize();
    const unsigned int n_steps = 40;
    std::vector<double> rate, serial_rate;
    for (unsigned int r = 0; r < n_repeats; ++r)
      {
        MPI_Barrier(MPI_COMM_WORLD);
        const auto start = std::chrono::steady_clock::now();
        for (unsigned int k = 0; k < n_steps; ++k)
          solver.step();
        double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), slowest = 0;
        MPI_Allreduce(&seconds, &slowest, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        rate.push_back(n_steps * n_spheres / slowest);
        if (rank == 0)
          std::printf("  repeat %u: %d rank(s) %.4g M sphere-steps/s\n", r + 1, n_ranks, rate.back() / 1e6);
      }
    if (n_ranks == 1)
      {
        // The one-rank integrator of dsemfem run, on the same bar.
        dsem::DsemSystem system(model, settings);
        dsem::ExplicitIntegrator integrator(system, solver.time_step(), dsem::Damping::none);
        dsem::VectorField v0(system.n_spheres());
        for (std::size_t s = 0; s < system.n_spheres(); ++s)
          v0.z[s] = 0.01;
        integrator.initialize(0.0, {}, v0);
        for (unsigned int r = 0; r < n_repeats; ++r)
          {
            const auto start = std::chrono::steady_clock::now();
            for (unsigned int k = 0; k < n_steps; ++k)
              integrator.step();
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            serial_rate.push_back(n_steps * n_spheres / seconds);
            std::printf("  repeat %u: one-rank ExplicitIntegrator (%d threads) %.4g M sphere-steps/s\n", r + 1,
                        omp_get_max_threads(), serial_rate.back() / 1e6);
          }
      }
    const double median_rate = median(rate);
    if (rank == 0)
      std::printf("dsem-slabs: %.0f spheres on %d MPI rank(s) (%d thread(s) each): %.4g M sphere-steps/s, "
                  "%.4g M per rank%s\n",
                  n_spheres, n_ranks, omp_get_max_threads(), median_rate / 1e6, median_rate / n_ranks / 1e6,
                  serial_rate.empty() ? "" : ("; one-rank integrator " + std::to_string(median(serial_rate) / 1e6) +
                                              " M sphere-steps/s").c_str());
    nlohmann::json result{{"n_spheres", n_spheres},
                          {"mpi_ranks", n_ranks},
                          {"threads_per_rank", omp_get_max_threads()},
                          {"steps_per_repeat", n_steps},
                          {"sphere_steps_per_second", rate},
                          {"sphere_steps_per_second_median", median_rate}};
    if (!serial_rate.empty())
      {
        result["one_rank_integrator_sphere_steps_per_second"] = serial_rate;
        result["one_rank_integrator_sphere_steps_per_second_median"] = median(serial_rate);
      }
    return result;
  }
} // namespace dsemfem
