#include "apps/bench/KernelMeasurement.h"

#include "dsem/base/Stopwatch.h"

#include <malloc.h>
#include <omp.h>

#include <cmath>

namespace dsemfem
{
  std::string KernelMeasurement::Features::name() const
  {
    std::string n = j2 ? "j2" : "elastic";
    if (fracture)
      n += "+breaking";
    if (contact)
      n += "+contact";
    return n;
  }

  double KernelMeasurement::allocated_bytes()
  {
    const struct mallinfo2 info = mallinfo2();
    return static_cast<double>(info.uordblks + info.hblkhd);
  }

  KernelMeasurement::KernelMeasurement(std::size_t spheres_per_edge) : KernelMeasurement(spheres_per_edge, Features()) {}

  KernelMeasurement::KernelMeasurement(std::size_t spheres_per_edge, Features features)
  {
    const double L = 1e-3;
    const double edge = (static_cast<double>(spheres_per_edge) - 1) * L;
    model_.geometry.size = {{edge, edge, edge}};
    model_.material.poisson_ratio = 0.3;
    model_.analysis.type = dsem::Analysis::Type::dynamic;
    if (features.j2)
      model_.material.plasticity = dsem::PlasticityModel::j2;
    dsem::DsemSettings settings;
    settings.sphere_radius = 0.5 * L;
    if (features.fracture) // checked every step, never reached by this small field
      settings.critical_stretch = 0.5;
    settings.contact = features.contact;

    const double before = allocated_bytes();
    system_ = std::make_unique<dsem::DsemSystem>(model_, settings);
    const std::size_t n = system_->n_spheres();
    // A smooth small displacement (strain ~ 1e-4, elastic), so that every bond and cell works.
    u0_.resize(n);
    for (std::size_t s = 0; s < n; ++s)
      {
        const auto x = system_->lattice().reference_position(s);
        u0_.x[s] = 1e-6 * std::sin(40 * x[1]), u0_.y[s] = 1e-6 * std::sin(30 * x[2]);
        u0_.z[s] = 1e-6 * std::cos(50 * x[0]);
      }
    integrator_ = std::make_unique<dsem::ExplicitIntegrator>(*system_, 0.9 * system_->time_step_bound(),
                                                             dsem::Damping::none);
    integrator_->initialize(0.0, u0_);
    // u0_ is the benchmark's own input, not the kernel's state.
    bytes_per_sphere_ = (allocated_bytes() - before - 3.0 * sizeof(double) * n) / static_cast<double>(n);
  }

  double KernelMeasurement::step_rate(int threads, unsigned int n_steps)
  {
    const int previous = omp_get_max_threads();
    omp_set_num_threads(threads);
    integrator_->step(); // first touch on this thread count
    const dsem::Stopwatch clock;
    for (unsigned int k = 0; k < n_steps; ++k)
      integrator_->step();
    const double seconds = clock.seconds();
    omp_set_num_threads(previous);
    return n_steps * static_cast<double>(n_spheres()) / seconds;
  }
} // namespace dsemfem
