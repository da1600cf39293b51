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
