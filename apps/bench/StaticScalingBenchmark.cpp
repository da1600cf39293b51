#include "apps/bench/StaticScalingBenchmark.h"

#include "apps/scene/DsemSection.h"
#include "apps/scene/Scene.h"
#include "dsem/base/Stopwatch.h"
#include "dsem/solvers/StaticNewtonSolver.h"
#include "dsem/system/DsemSystem.h"

#include <cmath>
#include <cstdio>

namespace dsemfem
{
  nlohmann::json StaticScalingBenchmark::run(unsigned int n_repeats)
  {
    nlohmann::json rows = nlohmann::json::array();
    double previous_dofs = 0, previous_time = 0;
    for (const unsigned int layers : layers_)
      {
        Scene scene;
        scene.read(std::string(DSEMFEM_SOURCE_DIR) + "/data/scenes/cantilever_static.prm",
                   {"DSEM/layers = " + std::to_string(layers), "DSEM/Static solver/tolerance = 1e-9"});
        dsem::DsemSystem system(scene.model(), DsemSection::parse(scene.prm()));
        std::vector<double> times;
        unsigned int iterations = 0;
        for (unsigned int r = 0; r < n_repeats; ++r)
          {
            dsem::VectorField u(system.n_spheres());
            const dsem::Stopwatch clock;
            iterations = dsem::StaticNewtonSolver(system).solve(1.0, u).iterations;
            times.push_back(clock.seconds());
          }
        const double time = median(times), dofs = static_cast<double>(system.n_dofs());
        // Growth exponent of the solve time with the unknowns against the previous size.
        const double exponent = previous_dofs > 0 ? std::log(time / previous_time) / std::log(dofs / previous_dofs) : 0;
        std::printf("  %2u layers: %8.0f unknowns, Newton %.3f s (%u iterations)%s", layers, dofs, time, iterations,
                    previous_dofs > 0 ? "" : "\n");
        if (previous_dofs > 0)
          std::printf(", time ~ unknowns^%.2f\n", exponent);
        std::fflush(stdout);
        rows.push_back({{"layers", layers},
                        {"n_spheres", system.n_spheres()},
                        {"unknowns", dofs},
                        {"newton_iterations", iterations},
                        {"seconds", times},
                        {"seconds_median", time},
                        {"exponent_against_previous", exponent}});
        previous_dofs = dofs, previous_time = time;
      }
    return {{"repeats", n_repeats}, {"sizes", rows}};
  }
} // namespace dsemfem
