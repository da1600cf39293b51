// Internal forces and strain energy of a lattice: f = -dW/du, the force the bonds and cells
// exert on the spheres. One loop per combination of features, chosen once at construction and
// compiled separately: a scene without plasticity or fracture runs a loop with no yield check
// and no broken-bond test in it.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/bonds/LatticeStiffness.h"
#include "dsem/model/Material.h"
#include "dsem/system/LatticeState.h"

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

namespace dsem
{
  class InternalForce
  {
  public:
    struct Features
    {
      PlasticityModel plasticity = PlasticityModel::none;
      bool fracture = false;         // report bonds beyond a critical stretch / plastic strain
      bool reference_kernel = false; // elastic and j2 lattices: the plain loop instead of ElasticRowKernel (tests)
    };

    // What a force evaluation reads and writes besides u and f.
    struct Context
    {
      const LatticeState *committed = nullptr; // spring: committed plastic elongations
      LatticeState *trial = nullptr;           // j2: return-mapped plastic strains (read); spring: written
      double spring_yield_strain = 0;          // spring: yield force = kn l yield strain
      double plastic_work = 0;                 // spring: plastic work of this evaluation (out)
      double critical_stretch = 0;             // fracture: stretch beyond which a bond breaks (0 = off)
      double critical_plastic_strain = 0;      // fracture, j2: mean equivalent plastic strain (0 = off)
      std::vector<std::pair<std::size_t, int>> *candidates = nullptr; // fracture: bonds to break (out)
      // j2 (may be null): adds -dW/de_p of every sphere's plastic strain (6 per sphere, xx yy zz
      // yz xz xy; the stress conjugate to it times the sphere's volume). The caller zeroes it.
      double *plastic_conjugate = nullptr;
    };

    explicit InternalForce(const LatticeStiffness &stiffness);
    InternalForce(const LatticeStiffness &stiffness, Features features);

    // Elastic lattices (no features): overwrites f, returns the strain energy W(u).
    double compute(const VectorField &u, VectorField &f) const;
    // With features: plasticity and fracture read and write `context`.
    double compute(const VectorField &u, VectorField &f, Context &context) const;

    // Force on sphere s from bond (s, d) (zero if absent): for section resultants.
    std::array<double, 3> bond_force(const VectorField &u, std::size_t s, int d, const Context *context = nullptr) const;

    // Love-Weber stress per sphere, sigma_s = (1/V_s) [sum_b f_b (x) (x_j - x_i) / 2 + cell
    // virials / 8], 9 entries per sphere (row-major). volume: owned volume per sphere.
    void sphere_stress(const VectorField &u, const std::vector<double> &volume, std::vector<double> &stress,
                       const Context *context = nullptr) const;

    const LatticeStiffness &stiffness() const { return stiffness_; }
    const Features &features() const { return features_; }
    bool has_features() const { return features_.plasticity != PlasticityModel::none || features_.fracture; }
    // Whether the vectorised row loop (ElasticRowKernel) serves this lattice and its features now
    // (not the plain loop); benchmarks and tests report it.
    bool uses_row_kernel() const;
    void set_features(const Features &features) { features_ = features; }

    using Kernel = double (*)(const LatticeStiffness &, const VectorField &, VectorField &, Context *);

  private:
    Kernel select_kernel() const;

    const LatticeStiffness &stiffness_;
    Features features_;
  };
} // namespace dsem
