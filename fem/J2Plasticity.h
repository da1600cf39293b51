// Small-strain J2 (von Mises) plasticity with linear isotropic hardening (H = 0: perfect
// plasticity), optionally capped at a saturation stress (dsem::Material::flow_stress), integrated
// by the radial return (backward Euler) with its consistent tangent.
// A constitutive evaluator in the MFEM/HOOMD sense: parameters + stress() + tangent(), no mesh,
// so it is tested on homogeneous strain paths alone and plugged into the FEM assembly loop.
#pragma once

#include "dsem/model/Material.h"

#include <deal.II/base/symmetric_tensor.h>

namespace fem
{
  class J2Plasticity
  {
  public:
    using Strain = dealii::SymmetricTensor<2, 3>;
    using Stress = dealii::SymmetricTensor<2, 3>;
    using Tangent = dealii::SymmetricTensor<4, 3>;

    // What a quadrature point remembers between converged load steps.
    struct State
    {
      Strain plastic_strain;                   // eps_p (deviatoric)
      double equivalent_plastic_strain = 0.0;  // alpha = integral of sqrt(2/3 deps_p:deps_p)
    };

    // The result of one return mapping from a converged state and a total strain.
    struct Response
    {
      Stress stress;
      State state;          // updated state (commit it only when the load step converged)
      bool yielding = false; // the step ended on the yield surface
      double plastic_increment = 0.0; // delta alpha of this step
    };

    J2Plasticity(double young_modulus, double poisson_ratio, double yield_stress, double hardening_modulus,
                 double saturation_stress = 0.0);
    explicit J2Plasticity(const dsem::Material &material);

    static const char *name() { return "j2"; }

    Response stress(const Strain &strain, const State &old_state) const;
    // The consistent (algorithmic) tangent d sigma / d eps of stress() at the same arguments.
    Tangent tangent(const Strain &strain, const State &old_state) const;
    // Both from one return mapping (what the Newton assembly needs).
    Response stress_and_tangent(const Strain &strain, const State &old_state, Tangent &tangent) const;

    const Tangent &elastic_tangent() const { return elastic_tangent_; }
    double bulk_modulus() const { return bulk_modulus_; }
    double shear_modulus() const { return shear_modulus_; }
    double yield_stress() const { return flow_.yield_stress; }
    double hardening_modulus() const { return flow_.hardening_modulus; }

    // Current yield stress min(sigma_y + H alpha, saturation stress).
    double flow_stress(const State &state) const { return flow_.flow_stress(state.equivalent_plastic_strain); }

    static double von_mises_stress(const Stress &stress);

  private:
    Response return_map(const Strain &strain, const State &old_state, Tangent *tangent) const;

    double bulk_modulus_;
    double shear_modulus_;
    dsem::Material flow_; // the flow stress law (yield stress, hardening, saturation)
    Tangent elastic_tangent_;
  };
} // namespace fem
