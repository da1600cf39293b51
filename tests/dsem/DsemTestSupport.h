// Small builders shared by the DSEM tests: a model of a box, settings, uniform deformations.
#pragma once

#include "dsem/model/Model.h"
#include "dsem/system/DsemSettings.h"
#include "dsem/base/VectorField.h"
#include "dsem/lattice/CubicLattice.h"

#include <array>
#include <cmath>
#include <random>

namespace dsem_test
{
  using Matrix3 = std::array<std::array<double, 3>, 3>;

  // A box of n spheres per direction (centres convention) with spacing L.
  inline dsem::Model box_model(std::array<int, 3> n, double L, double E, double nu, double rho = 7850)
  {
    dsem::Model m;
    m.material.young_modulus = E;
    m.material.poisson_ratio = nu;
    m.material.density = rho;
    m.geometry.size = {{(n[0] - 1) * L, (n[1] - 1) * L, (n[2] - 1) * L}};
    return m;
  }

  inline dsem::DsemSettings settings(dsem::StiffnessModel model, dsem::BoundaryRule rule, double L)
  {
    dsem::DsemSettings s;
    s.stiffness_model = model;
    s.boundary_rule = rule;
    s.sphere_radius = 0.5 * L;
    return s;
  }

  // u = G X (X relative to the lattice's first centre).
  inline dsem::VectorField affine_displacement(const dsem::CubicLattice &lattice, const Matrix3 &G)
  {
    dsem::VectorField u(lattice.n_spheres());
    const auto x0 = lattice.first_centre();
    for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
      {
        const auto X = lattice.reference_position(s);
        const double d[3] = {X[0] - x0[0], X[1] - x0[1], X[2] - x0[2]};
        u.set(s, {{G[0][0] * d[0] + G[0][1] * d[1] + G[0][2] * d[2], G[1][0] * d[0] + G[1][1] * d[1] + G[1][2] * d[2],
                   G[2][0] * d[0] + G[2][1] * d[1] + G[2][2] * d[2]}});
      }
    return u;
  }

  // Every component uniform in [-amplitude, amplitude], from a generator seeded with seed.
  inline dsem::VectorField random_field(std::size_t n, double amplitude, unsigned int seed)
  {
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> value(-amplitude, amplitude);
    dsem::VectorField f(n);
    for (int d = 0; d < 3; ++d)
      for (double &v : f.component(d))
        v = value(random);
    return f;
  }

  // Rotation by angle about a unit axis (Rodrigues).
  inline Matrix3 rotation(std::array<double, 3> axis, double angle)
  {
    const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    for (double &a : axis)
      a /= n;
    const double c = std::cos(angle), s = std::sin(angle), C = 1 - c;
    const double x = axis[0], y = axis[1], z = axis[2];
    return {{{{c + x * x * C, x * y * C - z * s, x * z * C + y * s}},
             {{y * x * C + z * s, c + y * y * C, y * z * C - x * s}},
             {{z * x * C - y * s, z * y * C + x * s, c + z * z * C}}}};
  }

  // Isotropic strain energy density 1/2 eps : C : eps of the symmetric part of G.
  inline double energy_density(const Matrix3 &G, double E, double nu)
  {
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    double eps[3][3], trace = 0, contraction = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        eps[i][j] = 0.5 * (G[i][j] + G[j][i]);
    for (int i = 0; i < 3; ++i)
      trace += eps[i][i];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        contraction += eps[i][j] * eps[i][j];
    return 0.5 * lambda * trace * trace + mu * contraction;
  }
} // namespace dsem_test
