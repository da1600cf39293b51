#include "fem/J2Plasticity.h"

#include <cmath>
#include <stdexcept>

namespace fem
{
  using dealii::SymmetricTensor;

  J2Plasticity::J2Plasticity(double young_modulus, double poisson_ratio, double yield_stress,
                             double hardening_modulus, double saturation_stress)
    : bulk_modulus_(young_modulus / (3 * (1 - 2 * poisson_ratio)))
    , shear_modulus_(young_modulus / (2 * (1 + poisson_ratio)))
  {
    if (!(young_modulus > 0) || !(poisson_ratio > -1 && poisson_ratio < 0.5) || !(yield_stress > 0) ||
        !(hardening_modulus >= 0) || !(saturation_stress == 0 || saturation_stress > yield_stress))
      throw std::invalid_argument(
        "J2Plasticity: needs E > 0, -1 < nu < 0.5, sigma_y > 0, H >= 0, saturation 0 or > sigma_y");
    flow_.yield_stress = yield_stress;
    flow_.hardening_modulus = hardening_modulus;
    flow_.saturation_stress = saturation_stress;
    elastic_tangent_ =
      bulk_modulus_ * dealii::outer_product(dealii::unit_symmetric_tensor<3>(), dealii::unit_symmetric_tensor<3>()) +
      2 * shear_modulus_ * dealii::deviator_tensor<3>();
  }

  J2Plasticity::J2Plasticity(const dsem::Material &m)
    : J2Plasticity(m.young_modulus, m.poisson_ratio, m.yield_stress, m.hardening_modulus, m.saturation_stress)
  {}

  double J2Plasticity::von_mises_stress(const Stress &stress)
  {
    return std::sqrt(1.5) * dealii::deviator(stress).norm();
  }

  J2Plasticity::Response J2Plasticity::return_map(const Strain &strain, const State &old_state,
                                                  Tangent *tangent) const
  {
    const double mu = shear_modulus_;
    const SymmetricTensor<2, 3> one = dealii::unit_symmetric_tensor<3>();
    const SymmetricTensor<2, 3> trial_deviator = 2 * mu * (dealii::deviator(strain) - old_state.plastic_strain);
    const double trial_norm = trial_deviator.norm();
    const double trial_equivalent = std::sqrt(1.5) * trial_norm;
    const double yield_function = trial_equivalent - flow_stress(old_state);

    Response r;
    const double pressure_part = bulk_modulus_ * dealii::trace(strain);
    if (yield_function <= 0)
      {
        r.stress = pressure_part * one + trial_deviator;
        r.state = old_state;
        if (tangent)
          *tangent = elastic_tangent_;
        return r;
      }

    // Radial return: the flow direction is the trial deviator's, the increment is closed form
    // because the flow stress is piecewise linear.
    const double delta_alpha =
      flow_.plastic_multiplier(trial_equivalent, old_state.equivalent_plastic_strain, mu);
    const SymmetricTensor<2, 3> n = trial_deviator / trial_norm;
    const double theta = 1 - 3 * mu * delta_alpha / trial_equivalent;
    r.stress = pressure_part * one + theta * trial_deviator;
    r.state.plastic_strain = old_state.plastic_strain + std::sqrt(1.5) * delta_alpha * n;
    r.state.equivalent_plastic_strain = old_state.equivalent_plastic_strain + delta_alpha;
    r.yielding = true;
    r.plastic_increment = delta_alpha;
    if (tangent)
      {
        const double H = flow_.hardening_slope(r.state.equivalent_plastic_strain);
        const double theta_bar = 3 * mu / (3 * mu + H) - 3 * mu * delta_alpha / trial_equivalent;
        *tangent = bulk_modulus_ * dealii::outer_product(one, one) + 2 * mu * theta * dealii::deviator_tensor<3>() -
                   2 * mu * theta_bar * dealii::outer_product(n, n);
      }
    return r;
  }

  J2Plasticity::Response J2Plasticity::stress(const Strain &strain, const State &old_state) const
  {
    return return_map(strain, old_state, nullptr);
  }

  J2Plasticity::Tangent J2Plasticity::tangent(const Strain &strain, const State &old_state) const
  {
    Tangent t;
    return_map(strain, old_state, &t);
    return t;
  }

  J2Plasticity::Response J2Plasticity::stress_and_tangent(const Strain &strain, const State &old_state,
                                                          Tangent &tangent) const
  {
    return return_map(strain, old_state, &tangent);
  }
} // namespace fem
