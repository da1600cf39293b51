// Small-strain von Mises plasticity with linear isotropic hardening, optionally capped at a
// saturation stress (Material::flow_stress), by radial return (Simo & Hughes 1998, box 3.1): the
// trial deviatoric stress s = 2 mu (dev e - e_p) is scaled back onto the yield surface
// sqrt(3/2) |s| = flow(alpha) when it lies outside. Flow is
// deviatoric, so plastic strain keeps the volume. Symmetric tensors are stored as
// (xx, yy, zz, yz, xz, xy) tensor components.
#pragma once

#include "dsem/model/Material.h"

#include <array>

namespace dsem
{
  class J2ReturnMapping
  {
  public:
    using Symmetric = std::array<double, 6>;

    J2ReturnMapping(double young_modulus, double poisson_ratio, double yield_stress, double hardening_modulus,
                    double saturation_stress = 0.0);
    explicit J2ReturnMapping(const Material &material);

    // From the total strain and the committed plastic strain / equivalent plastic strain, the
    // new ones and the stress. Returns the plastic multiplier (0 for an elastic step).
    double update(const Symmetric &strain, const Symmetric &plastic_old, double alpha_old, Symmetric &plastic_new,
                  double &alpha_new, Symmetric &stress) const;

    Symmetric stress(const Symmetric &strain, const Symmetric &plastic) const;
    double yield_stress(double alpha) const { return flow_.flow_stress(alpha); }
    double lambda() const { return lambda_; }
    double mu() const { return mu_; }
    // d yield_stress / d alpha at alpha: H below the saturation stress, 0 on it.
    double hardening_slope(double alpha) const { return flow_.hardening_slope(alpha); }
    // The multiplier that returns a von Mises stress q to the flow stress when the stress falls by
    // 3 mu per unit multiplier (Material::plastic_multiplier; mu need not be the material's).
    double plastic_multiplier(double q, double alpha, double mu) const { return flow_.plastic_multiplier(q, alpha, mu); }
    static double von_mises(const Symmetric &stress);
    static double trace(const Symmetric &a) { return a[0] + a[1] + a[2]; }
    // a : b of symmetric tensors.
    static double contract(const Symmetric &a, const Symmetric &b) { return contract(a.data(), b.data()); }
    // The same on 6 stored components (a sphere's entries of a per-sphere array).
    static double contract(const double *a, const double *b)
    {
      return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5]);
    }

  private:
    double lambda_, mu_;
    Material flow_; // the flow stress law (yield stress, hardening, saturation)
  };
} // namespace dsem
