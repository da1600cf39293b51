// Isotropic linear elasticity as a constitutive evaluator with the same interface as
// J2Plasticity, so the assembly loop instantiated for it has no yield check in it.
#pragma once

#include "fem/J2Plasticity.h"

namespace fem
{
  class LinearElasticity
  {
  public:
    using Strain = J2Plasticity::Strain;
    using Stress = J2Plasticity::Stress;
    using Tangent = J2Plasticity::Tangent;
    using State = J2Plasticity::State; // unused history, kept so both laws share one storage
    using Response = J2Plasticity::Response;

    LinearElasticity(double young_modulus, double poisson_ratio)
      : lambda_(young_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio)))
      , mu_(young_modulus / (2 * (1 + poisson_ratio)))
    {
      const dealii::SymmetricTensor<2, 3> one = dealii::unit_symmetric_tensor<3>();
      tangent_ = lambda_ * dealii::outer_product(one, one) + 2 * mu_ * dealii::identity_tensor<3>();
    }

    static const char *name() { return "elastic"; }

    Response stress(const Strain &strain, const State &old_state) const
    {
      Response r;
      r.stress = lambda_ * dealii::trace(strain) * dealii::unit_symmetric_tensor<3>() + 2 * mu_ * strain;
      r.state = old_state;
      return r;
    }
    const Tangent &tangent(const Strain &, const State &) const { return tangent_; }
    Response stress_and_tangent(const Strain &strain, const State &old_state, Tangent &tangent) const
    {
      tangent = tangent_;
      return stress(strain, old_state);
    }
    const Tangent &elastic_tangent() const { return tangent_; }

  private:
    double lambda_;
    double mu_;
    Tangent tangent_;
  };
} // namespace fem
