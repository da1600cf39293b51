// Scene models used by the FEM tests, built in code (the same dsem::Model a scene file gives).
#pragma once

#include "dsem/model/Model.h"

#include <array>
#include <cmath>
#include <functional>
#include <string>

namespace fem_test
{
  inline void fix(dsem::Model &m, const std::string &region, std::array<bool, 3> components)
  {
    dsem::Constraint c;
    c.region = dsem::Region::parse(region);
    c.type = dsem::Constraint::Type::fixed;
    c.components = components;
    for (auto &v : c.value)
      v = dsem::TimeFunction::constant(0.0);
    m.constraints.push_back(c);
  }

  inline void displace(dsem::Model &m, const std::string &region, int component, std::function<double(double)> u)
  {
    dsem::Constraint c;
    c.region = dsem::Region::parse(region);
    c.type = dsem::Constraint::Type::displacement;
    c.components = {{false, false, false}};
    c.components[component] = true;
    for (auto &v : c.value)
      v = dsem::TimeFunction::constant(0.0);
    c.value[component] = dsem::TimeFunction{"u(t)", u};
    m.constraints.push_back(c);
  }

  inline void press(dsem::Model &m, const std::string &face, double p)
  {
    dsem::PressureLoad load;
    load.face = dsem::Region::parse(face);
    load.value = dsem::TimeFunction{"p*t", [p](double t) { return p * t; }};
    m.loads.pressures.push_back(load);
  }

  inline void force(dsem::Model &m, const std::string &region, std::array<double, 3> f)
  {
    dsem::RegionForce load;
    load.region = dsem::Region::parse(region);
    for (int d = 0; d < 3; ++d)
      {
        const double v = f[d];
        load.value[d] = dsem::TimeFunction{"f*t", [v](double t) { return v * t; }};
      }
    m.loads.forces.push_back(load);
  }

  inline dsem::Model steel()
  {
    dsem::Model m;
    m.material.young_modulus = 200e9;
    m.material.poisson_ratio = 0.3;
    m.material.density = 7850;
    m.material.yield_stress = 250e6;
    m.analysis.n_load_steps = 1;
    m.analysis.end_time = 1;
    return m;
  }

  // Quarter of a square plate a x a x t (x, y in [0, a/2], symmetry planes x- and y-), uniform
  // pressure q on the top face z+ (at t = 1). Edges x+, y+ clamped, or simply supported in the
  // 3D "hard" sense of the Navier solution: w = 0 and no tangential displacement on the face.
  inline dsem::Model quarter_plate(double a, double t, double q, bool clamped)
  {
    dsem::Model m = steel();
    m.geometry.origin = {{0, 0, 0}};
    m.geometry.size = {{a / 2, a / 2, t}};
    fix(m, "x-", {{true, false, false}});
    fix(m, "y-", {{false, true, false}});
    if (clamped)
      {
        fix(m, "x+", {{true, true, true}});
        fix(m, "y+", {{true, true, true}});
      }
    else
      {
        fix(m, "x+", {{false, true, true}});
        fix(m, "y+", {{true, false, true}});
      }
    press(m, "z+", q);
    m.output.reactions.push_back({"edge_x", dsem::Region::parse("x+")});
    m.output.reactions.push_back({"edge_y", dsem::Region::parse("y+")});
    m.output.reactions.push_back({"supports", dsem::Region::parse("all")}); // edges share a corner line
    return m;
  }

  inline double plate_rigidity(double E, double nu, double t) { return E * t * t * t / (12 * (1 - nu * nu)); }

  // Centre deflection of the simply supported square plate under uniform load q, Navier double
  // series; with shear, the first-order (Mindlin-Reissner, kappa = 5/6) term of each mode.
  inline double navier_centre_deflection(double a, double t, double E, double nu, double q, bool with_shear)
  {
    const double D = plate_rigidity(E, nu, t), G = E / (2 * (1 + nu)), kappa = 5.0 / 6.0;
    double w = 0;
    for (int m = 1; m < 600; m += 2)
      for (int n = 1; n < 600; n += 2)
        {
          const double alpha2 = (m * m + n * n) * M_PI * M_PI / (a * a);
          const double load = 16 * q / (M_PI * M_PI * m * n);
          const double sign = (((m - 1) / 2 + (n - 1) / 2) % 2) ? -1.0 : 1.0;
          w += sign * load * (1 / (D * alpha2 * alpha2) + (with_shear ? 1 / (kappa * G * t * alpha2) : 0.0));
        }
    return w;
  }

  // Beam along x: length L, width b (y), height h (z). Root face x- is the beam-theory clamp: a
  // symmetry plane (u_x = 0) with the mid lines holding u_y and u_z, so the root section stays
  // plane but contracts freely; a fully fixed face would add a lateral constraint there.
  inline dsem::Model beam(double L, double b, double h, bool symmetric_root)
  {
    dsem::Model m = steel();
    m.geometry.size = {{L, b, h}};
    if (symmetric_root)
      {
        fix(m, "x-", {{true, false, false}});
        fix(m, "box(0, 0, " + std::to_string(h / 2) + ", 0, " + std::to_string(b) + ", " + std::to_string(h / 2) + ")",
            {{false, false, true}});
        fix(m, "box(0, " + std::to_string(b / 2) + ", 0, 0, " + std::to_string(b / 2) + ", " + std::to_string(h) + ")",
            {{false, true, false}});
      }
    else
      fix(m, "x-", {{true, true, true}});
    m.output.probes.push_back({"tip", dsem::Region::parse("x+")});
    m.output.reactions.push_back({"tip", dsem::Region::parse("x+")});
    m.output.reactions.push_back({"root", dsem::Region::parse("x-")});
    return m;
  }
} // namespace fem_test
