#include "apps/bench/CantileverStaticBenchmark.h"

#include "apps/scene/DsemSection.h"
#include "apps/scene/Scene.h"
#include "dsem/base/Stopwatch.h"
#include "dsem/solvers/DynamicRelaxationSolver.h"
#include "dsem/solvers/StaticNewtonSolver.h"
#include "dsem/system/DsemSystem.h"

#include <cmath>
#include <cstdio>

namespace dsemfem
{
  nlohmann::json CantileverStaticBenchmark::run(unsigned int n_repeats)
  {
    Scene scene;
    scene.read(std::string(DSEMFEM_SOURCE_DIR) + "/data/scenes/cantilever_static.prm",
               {"DSEM/Static solver/tolerance = 1e-9"});
    dsem::DsemSystem system(scene.model(), DsemSection::parse(scene.prm()));
    const auto tip = system.select(dsem::Region::parse("x+"), "tip");
    auto tip_deflection = [&](const dsem::VectorField &u) {
      double w = 0;
      for (std::size_t s : tip)
        w += u.z[s] / tip.size();
      return -w;
    };

    std::vector<double> newton_times, relaxation_times;
    dsem::VectorField u_newton(system.n_spheres());
    unsigned int newton_iterations = 0;
    std::size_t relaxation_steps = 0;
    double difference = 0;
    for (unsigned int r = 0; r < n_repeats; ++r)
      {
        u_newton = dsem::VectorField(system.n_spheres());
        dsem::Stopwatch start;
        newton_iterations = dsem::StaticNewtonSolver(system).solve(1.0, u_newton).iterations;
        newton_times.push_back(start.seconds());

        start.restart();
        dsem::DynamicRelaxationSolver relaxation(system, 0.9 * system.time_step_bound());
        relaxation_steps = relaxation.solve(1.0).steps;
        relaxation_times.push_back(start.seconds());
        const dsem::VectorField &u = relaxation.integrator().displacement();
        double largest = 0;
        difference = 0;
        for (int d = 0; d < 3; ++d)
          for (std::size_t s = 0; s < system.n_spheres(); ++s)
            {
              difference = std::max(difference, std::abs(u.component(d)[s] - u_newton.component(d)[s]));
              largest = std::max(largest, std::abs(u_newton.component(d)[s]));
            }
        difference /= largest;
        std::printf("  repeat %u: Newton %.3f s (%u iterations), dynamic relaxation %.3f s (%zu steps)\n", r + 1,
                    newton_times.back(), newton_iterations, relaxation_times.back(), relaxation_steps);
      }
    const double length = 0.16, h = 0.008, E = 200e9, nu = 0.3, P = 10;
    const double I = h * h * h * h / 12, A = h * h, G = E / (2 * (1 + nu)), kappa = 10 * (1 + nu) / (12 + 11 * nu);
    const double timoshenko = P * length * length * length / (3 * E * I) + P * length / (kappa * G * A);
    const double newton = median(newton_times), relaxation = median(relaxation_times);
    std::printf("cantilever-static: %zu spheres; Newton median %.3f s, dynamic relaxation median %.3f s "
                "(%.1fx); max |u_DR - u_Newton| / max |u| = %.2e; tip / Timoshenko = %.4f\n",
                system.n_spheres(), newton, relaxation, relaxation / newton, difference,
                tip_deflection(u_newton) / timoshenko);
    return {{"n_spheres", system.n_spheres()},
            {"repeats", n_repeats},
            {"newton_seconds_median", newton},
            {"newton_seconds", newton_times},
            {"newton_iterations", newton_iterations},
            {"relaxation_seconds_median", relaxation},
            {"relaxation_seconds", relaxation_times},
            {"relaxation_steps", relaxation_steps},
            {"relaxation_over_newton", relaxation / newton},
            {"max_relative_difference", difference},
            {"tip_over_timoshenko", tip_deflection(u_newton) / timoshenko}};
  }
} // namespace dsemfem
