// The spring law of one bond as the row kernel evaluates it, lane by lane (issue 8): shared by
// ElasticRowKernel and the roofline benchmark's in-cache measurement of the kernel's bond loop.
#pragma once

#include <cmath>

namespace dsem
{
  class RowBondLaw
  {
  public:
    // Force (gx, gy, gz) on the first sphere of a bond along X (length l0, unit vector n) with
    // displacement difference du = (dx, dy, dz) (towards the second sphere when stretched);
    // returns twice the energy (the caller halves the row's sum, exactly: one multiplication per
    // bond less). kn, ks: the bond's stiffness (0 for a lane that must add nothing). j2: the spring
    // acts on the length less its plastic rest length l_p = sqrt(l0^2 + 2 l0 `plastic`) (`plastic`
    // = X . e_p X / l0; InternalForce's bond law says why), and `axial` is its force kn (elastic
    // elongation) times l0 / l_p, the factor of the conjugate.
    template <bool classic, bool j2 = false>
    __attribute__((always_inline)) static inline double evaluate(double dx, double dy, double dz, const double X[3],
                                                                 double l0, const double n[3], double kn, double ks,
                                                                 double &gx, double &gy, double &gz, double plastic,
                                                                 double &axial)
    {
      (void)plastic, (void)axial;
      if constexpr (classic)
        {
          (void)X, (void)l0;
          const double dn = n[0] * dx + n[1] * dy + n[2] * dz;
          const double tx = dx - dn * n[0], ty = dy - dn * n[1], tz = dz - dn * n[2];
          gx = kn * dn * n[0] + ks * tx, gy = kn * dn * n[1] + ks * ty, gz = kn * dn * n[2] + ks * tz;
          return kn * dn * dn + ks * (tx * tx + ty * ty + tz * tz);
        }
      else
        {
          (void)n, (void)ks;
          // elongation = (|X + du|^2 - l0^2) / (l + l0) without cancellation, the numerator as
          // du . (X + q) = 2 X . du + du . du (three multiplications instead of six: the loop is
          // bound by the multiply pipes); one division serves both the elongation and the force
          // scale kn elongation / l.
          const double qx = X[0] + dx, qy = X[1] + dy, qz = X[2] + dz;
          const double length = std::sqrt(qx * qx + qy * qy + qz * qz);
          const double numerator = dx * (X[0] + qx) + dy * (X[1] + qy) + dz * (X[2] + qz);
          // nr = elastic elongation / length (one division for both, as without plasticity).
          double rest = l0, nr;
          if constexpr (j2)
            {
              // l - l_p = (numerator (l0 + l_p) - 2 l0 plastic (l + l0)) / ((l + l0)(l0 + l_p)):
              // one division, as without plasticity.
              rest = std::sqrt(l0 * l0 + 2 * l0 * plastic);
              const double sum = l0 + rest;
              nr = (numerator * sum - 2 * l0 * plastic * (length + l0)) / (length * (length + l0) * sum);
            }
          else
            nr = numerator / (length * (length + l0));
          const double scale = kn * nr, elongation = nr * length;
          if constexpr (j2)
            axial = kn * elongation * l0 / rest;
          gx = scale * qx, gy = scale * qy, gz = scale * qz;
          return kn * elongation * elongation;
        }
    }
  };
} // namespace dsem
