// Isotropic material of a scene, shared by DSEM and FEM so both model the same solid.
#pragma once

namespace dsem
{
  enum class PlasticityModel
  {
    none,  // linear elastic
    j2,    // von Mises, per-sphere return mapping (DSEM) / quadrature-point (FEM)
    spring // seed-style elastic-perfectly-plastic springs (DSEM only)
  };

  struct Material
  {
    double young_modulus = 200e9; // E [Pa]
    double poisson_ratio = 0.3;   // nu
    double density = 7850;        // rho [kg/m^3]
    PlasticityModel plasticity = PlasticityModel::none;
    double yield_stress = 250e6;     // sigma_y [Pa]
    double hardening_modulus = 0.0;  // linear isotropic hardening H [Pa]
    // Flow stress at which the hardening stops (perfect plasticity beyond) [Pa]; 0: no cap.
    double saturation_stress = 0.0;

    // The flow stress min(sigma_y + H alpha, saturation) at equivalent plastic strain alpha, its
    // slope there, and the plastic multiplier of a radial return from a trial equivalent stress q
    // that exceeds flow_stress(alpha) (shear modulus mu): the root of q - 3 mu d = flow(alpha + d),
    // closed form because the flow stress is piecewise linear.
    double flow_stress(double alpha) const { return capped(alpha) ? saturation_stress : linear_flow_stress(alpha); }
    double hardening_slope(double alpha) const { return capped(alpha) ? 0.0 : hardening_modulus; }
    double plastic_multiplier(double q, double alpha, double mu) const
    {
      const double d = (q - flow_stress(alpha)) / (3 * mu + hardening_slope(alpha));
      if (!capped(alpha) && capped(alpha + d))
        return (q - saturation_stress) / (3 * mu); // the cap is reached within the step
      return d;
    }
    double linear_flow_stress(double alpha) const { return yield_stress + hardening_modulus * alpha; }
    // On the cap (where the slope is 0).
    bool capped(double alpha) const { return saturation_stress > 0 && linear_flow_stress(alpha) >= saturation_stress; }

    double lame_lambda() const
    {
      return young_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio));
    }
    double shear_modulus() const { return young_modulus / (2 * (1 + poisson_ratio)); }
    double bulk_modulus() const { return young_modulus / (3 * (1 - 2 * poisson_ratio)); }
    // P-wave modulus lambda + 2 mu
    double p_wave_modulus() const { return lame_lambda() + 2 * shear_modulus(); }
  };
} // namespace dsem
