// Interior stiffnesses of the lattice: normal and tangential spring stiffness per bond family
// (edge e, face diagonal d) and the per-cell volumetric modulus K_v.
#pragma once

namespace dsem
{
  struct SpringConstants
  {
    double kn_edge = 0, ks_edge = 0;         // [N/m]
    double kn_diagonal = 0, ks_diagonal = 0; // [N/m]
    double volumetric_modulus = 0;           // K_v [Pa]: cell energy 1/2 K_v L^3 theta^2
  };
} // namespace dsem
