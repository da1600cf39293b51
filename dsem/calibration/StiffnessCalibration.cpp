#include "dsem/calibration/StiffnessCalibration.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace dsem
{
  SpringConstants StiffnessCalibration::interior(double E, double nu, double L, StiffnessModel model, double eta)
  {
    if (!(eta > 0))
      throw std::invalid_argument("closure eta must be positive");
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
    const double mu = E / (2 * (1 + nu));
    SpringConstants k;
    // At nu = 1/4 (lambda = mu up to round-off) both branches agree; take the central one.
    if (model == StiffnessModel::objective && lambda >= mu * (1 - 1e-12))
      {
        // Central springs alone give lambda = mu; the volumetric term supplies the rest.
        k.kn_edge = k.kn_diagonal = mu * L;
        k.ks_edge = k.ks_diagonal = 0;
        k.volumetric_modulus = std::max(lambda - mu, 0.0);
        return k;
      }
    k.kn_edge = (3 * lambda + 2 * mu) * L / (1 + 4 * eta);
    k.kn_diagonal = eta * k.kn_edge;
    k.ks_edge = k.kn_edge - lambda * L;
    k.ks_diagonal = k.kn_diagonal - lambda * L;
    if (model == StiffnessModel::objective && (k.ks_edge < 0 || k.ks_diagonal < 0))
      throw std::invalid_argument("closure eta = " + std::to_string(eta) + " gives a negative tangential spring at nu = " +
                                  std::to_string(nu) + "; the objective model needs ks >= 0 (eta = 1 always works)");
    return k;
  }

  std::array<double, 3> StiffnessCalibration::cubic_constants(const SpringConstants &k, double L)
  {
    const double Kv = k.volumetric_modulus;
    const double c11 = (k.kn_edge + 2 * k.kn_diagonal + 2 * k.ks_diagonal) / L + Kv;
    const double c12 = (k.kn_diagonal - k.ks_diagonal) / L + Kv;
    const double c44 = (k.kn_diagonal + k.ks_diagonal + 0.5 * k.ks_edge) / L;
    return {{c11, c12, c44}};
  }
} // namespace dsem
