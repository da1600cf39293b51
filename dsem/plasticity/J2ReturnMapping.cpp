#include "dsem/plasticity/J2ReturnMapping.h"

#include <cmath>
#include <stdexcept>

namespace dsem
{
  J2ReturnMapping::J2ReturnMapping(double E, double nu, double sigma_y, double H, double saturation)
    : lambda_(E * nu / ((1 + nu) * (1 - 2 * nu))), mu_(E / (2 * (1 + nu)))
  {
    flow_.yield_stress = sigma_y;
    flow_.hardening_modulus = H;
    flow_.saturation_stress = saturation;
    if (!(saturation == 0 || saturation > sigma_y))
      throw std::invalid_argument("J2ReturnMapping: the saturation stress must be 0 (none) or above the yield stress");
  }

  J2ReturnMapping::J2ReturnMapping(const Material &m)
    : J2ReturnMapping(m.young_modulus, m.poisson_ratio, m.yield_stress, m.hardening_modulus, m.saturation_stress)
  {}

  J2ReturnMapping::Symmetric J2ReturnMapping::stress(const Symmetric &strain, const Symmetric &plastic) const
  {
    Symmetric elastic, s;
    for (int c = 0; c < 6; ++c)
      elastic[c] = strain[c] - plastic[c];
    const double volumetric = lambda_ * trace(elastic);
    for (int c = 0; c < 6; ++c)
      s[c] = 2 * mu_ * elastic[c] + (c < 3 ? volumetric : 0.0);
    return s;
  }

  double J2ReturnMapping::von_mises(const Symmetric &stress)
  {
    const double p = trace(stress) / 3;
    Symmetric dev = stress;
    for (int c = 0; c < 3; ++c)
      dev[c] -= p;
    return std::sqrt(1.5 * contract(dev, dev));
  }

  double J2ReturnMapping::update(const Symmetric &strain, const Symmetric &plastic_old, double alpha_old,
                                 Symmetric &plastic_new, double &alpha_new, Symmetric &stress_out) const
  {
    Symmetric trial = stress(strain, plastic_old);
    const double p = trace(trial) / 3;
    Symmetric s = trial;
    for (int c = 0; c < 3; ++c)
      s[c] -= p;
    const double q = std::sqrt(1.5 * contract(s, s));
    const double f = q - yield_stress(alpha_old);
    plastic_new = plastic_old;
    alpha_new = alpha_old;
    if (f <= 0)
      {
        stress_out = trial;
        return 0.0;
      }
    // Radial return: d_gamma = f / (3 mu + H) (H = 0 on the saturation stress); flow direction
    // n = 3/2 s / q.
    const double d_gamma = flow_.plastic_multiplier(q, alpha_old, mu_);
    const double scale = 1.0 - 3 * mu_ * d_gamma / q;
    for (int c = 0; c < 6; ++c)
      {
        plastic_new[c] += d_gamma * 1.5 * s[c] / q;
        s[c] *= scale;
      }
    alpha_new = alpha_old + d_gamma;
    stress_out = s;
    for (int c = 0; c < 3; ++c)
      stress_out[c] += p;
    return d_gamma;
  }
} // namespace dsem
