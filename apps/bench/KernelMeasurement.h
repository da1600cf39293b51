// A cube of n^3 spheres (steel, L = 1 mm, objective springs, cell rule) with a smooth small
// displacement, and undamped explicit steps on it: what the kernel benchmarks share. Optional
// features switch on the code paths a scene would use (j2 plasticity, bond breaking, contact)
// without changing the elastic state, so that their figures measure the cost of the code path.
#pragma once

#include "dsem/integrators/ExplicitIntegrator.h"
#include "dsem/system/DsemSystem.h"

#include <cstddef>
#include <memory>
#include <string>

namespace dsemfem
{
  class KernelMeasurement
  {
  public:
    struct Features
    {
      bool j2 = false, fracture = false, contact = false;
      std::string name() const;
    };

    KernelMeasurement(std::size_t spheres_per_edge, Features features);
    explicit KernelMeasurement(std::size_t spheres_per_edge); // elastic

    std::size_t n_spheres() const { return system_->n_spheres(); }
    double n_bonds() const { return static_cast<double>(system_->lattice().n_bonds()); }
    // Heap bytes held by the system and its integrator, per sphere (allocator statistics).
    double bytes_per_sphere() const { return bytes_per_sphere_; }
    const dsem::DsemSystem &system() const { return *system_; }
    const dsem::VectorField &initial_displacement() const { return u0_; }

    // Sphere-steps per second of n_steps explicit steps on `threads` OpenMP threads.
    double step_rate(int threads, unsigned int n_steps);

    // Heap bytes currently allocated by this process.
    static double allocated_bytes();

  private:
    dsem::Model model_;
    std::unique_ptr<dsem::DsemSystem> system_;
    std::unique_ptr<dsem::ExplicitIntegrator> integrator_;
    dsem::VectorField u0_;
    double bytes_per_sphere_ = 0;
  };
} // namespace dsemfem
