// J2 plasticity on homogeneous strain paths, without a mesh: uniaxial stress and uniaxial strain
// (monotonic, unloading, cyclic) against closed forms and an exact 1D integration, and the
// consistent tangent against central finite differences.
#include "fem/J2Plasticity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

using fem::J2Plasticity;
using dealii::SymmetricTensor;

namespace
{
  constexpr double E = 200e9, nu = 0.3, sigma_y = 250e6;

  // Uniaxial stress: find the lateral strain e (eps_22 = eps_33 = e by symmetry) with sigma_22 = 0
  // by Newton on the consistent tangent.
  struct UniaxialStress
  {
    double stress, lateral_strain;
    J2Plasticity::State state;
  };

  UniaxialStress uniaxial_stress(const J2Plasticity &law, double axial, const J2Plasticity::State &old, double guess)
  {
    double e = guess;
    for (int it = 0; it < 50; ++it)
      {
        SymmetricTensor<2, 3> strain;
        strain[0][0] = axial;
        strain[1][1] = strain[2][2] = e;
        J2Plasticity::Tangent c;
        const J2Plasticity::Response r = law.stress_and_tangent(strain, old, c);
        if (std::abs(r.stress[1][1]) <= 1e-13 * sigma_y)
          return {r.stress[0][0], e, r.state};
        e -= r.stress[1][1] / (c[1][1][1][1] + c[1][1][2][2]);
      }
    ADD_FAILURE() << "lateral Newton did not converge at axial strain " << axial;
    return {0, 0, old};
  }

  // Exact 1D elastoplasticity with linear isotropic hardening for a path whose increments are
  // monotonic (backward Euler is exact then: the flow direction cannot change within one).
  struct OneDimensional
  {
    double H, plastic = 0, alpha = 0;
    double step(double strain)
    {
      const double trial = E * (strain - plastic);
      const double f = std::abs(trial) - (sigma_y + H * alpha);
      if (f <= 0)
        return trial;
      const double d = f / (E + H), sign = trial > 0 ? 1.0 : -1.0;
      plastic += sign * d;
      alpha += d;
      return trial - sign * E * d;
    }
  };

  std::vector<double> path(const std::vector<double> &vertices, int per_segment)
  {
    std::vector<double> p{vertices[0]};
    for (std::size_t v = 1; v < vertices.size(); ++v)
      for (int k = 1; k <= per_segment; ++k)
        p.push_back(vertices[v - 1] + (vertices[v] - vertices[v - 1]) * k / per_segment);
    return p;
  }

  void check_uniaxial_stress_path(double H, const std::vector<double> &vertices)
  {
    const J2Plasticity law(E, nu, sigma_y, H);
    J2Plasticity::State state;
    OneDimensional reference{H};
    double e = 0;
    for (const double strain : path(vertices, 7))
      {
        const UniaxialStress r = uniaxial_stress(law, strain, state, e);
        const double expected = reference.step(strain);
        EXPECT_NEAR(r.stress, expected, 1e-10 * sigma_y) << "H = " << H << ", axial strain " << strain;
        // Elastic lateral contraction plus incompressible plastic flow.
        const double lateral = -nu * expected / E - 0.5 * reference.plastic;
        EXPECT_NEAR(r.lateral_strain, lateral, 1e-10 * sigma_y / E) << "axial strain " << strain;
        EXPECT_NEAR(r.state.equivalent_plastic_strain, reference.alpha, 1e-10 * sigma_y / E);
        EXPECT_NEAR(r.state.plastic_strain[0][0], reference.plastic, 1e-10 * sigma_y / E);
        state = r.state;
        e = r.lateral_strain;
      }
  }
} // namespace

TEST(FemJ2Plasticity, UniaxialStressMonotonicMatchesClosedForm)
{
  const double eps_y = sigma_y / E;
  for (const double H : {0.0, 2e9, 20e9})
    {
      const J2Plasticity law(E, nu, sigma_y, H);
      const double tangent_modulus = E * H / (E + H);
      J2Plasticity::State state;
      double e = 0;
      for (const double strain : path({0.0, 0.5 * eps_y, eps_y, 2 * eps_y, 5 * eps_y, 10 * eps_y}, 4))
        {
          const UniaxialStress r = uniaxial_stress(law, strain, state, e);
          const double expected = strain <= eps_y ? E * strain : sigma_y + tangent_modulus * (strain - eps_y);
          EXPECT_NEAR(r.stress, expected, 1e-10 * sigma_y) << "H = " << H << ", strain " << strain;
          state = r.state;
          e = r.lateral_strain;
        }
    }
}

// Bilinear hardening capped at a saturation stress: in uniaxial stress the stress follows
// sigma_y + E_t (eps - eps_y) up to the cap and stays on it (the step that crosses the cap
// included), while the equivalent plastic strain keeps growing as eps - sigma / E.
TEST(FemJ2Plasticity, SaturationStressCapsTheUniaxialStress)
{
  const double eps_y = sigma_y / E, H = 2e9, saturation = 400e6;
  const J2Plasticity law(E, nu, sigma_y, H, saturation);
  const double tangent_modulus = E * H / (E + H);
  const double eps_cap = eps_y + (saturation - sigma_y) / tangent_modulus; // 0.0763
  J2Plasticity::State state;
  double e = 0;
  int n_capped = 0;
  for (const double strain : path({0.0, 0.5 * eps_cap, 0.97 * eps_cap, 1.03 * eps_cap, 3 * eps_cap}, 5))
    {
      const UniaxialStress r = uniaxial_stress(law, strain, state, e);
      const double expected = strain <= eps_y     ? E * strain
                              : strain <= eps_cap ? sigma_y + tangent_modulus * (strain - eps_y)
                                                  : saturation;
      EXPECT_NEAR(r.stress, expected, 1e-9 * sigma_y) << "strain " << strain;
      if (strain > eps_cap)
        {
          ++n_capped;
          EXPECT_NEAR(r.state.equivalent_plastic_strain, strain - saturation / E, 1e-12) << "strain " << strain;
          EXPECT_EQ(law.flow_stress(r.state), saturation);
        }
      state = r.state;
      e = r.lateral_strain;
    }
  EXPECT_GE(n_capped, 5);
  // Without the cap the same law hardens on: 2.5 x the cap's stress at 3 eps_cap.
  const J2Plasticity linear(E, nu, sigma_y, H);
  EXPECT_GT(uniaxial_stress(linear, 3 * eps_cap, J2Plasticity::State(), 0.0).stress, 1.5 * saturation);
}

TEST(FemJ2Plasticity, UniaxialStressUnloadingIsElastic)
{
  const double eps_y = sigma_y / E, H = 10e9;
  const J2Plasticity law(E, nu, sigma_y, H);
  J2Plasticity::State state;
  double e = 0, peak_stress = 0;
  for (const double strain : path({0.0, 4 * eps_y}, 8))
    {
      const UniaxialStress r = uniaxial_stress(law, strain, state, e);
      state = r.state;
      e = r.lateral_strain;
      peak_stress = r.stress;
    }
  const double alpha_peak = state.equivalent_plastic_strain;
  EXPECT_NEAR(peak_stress, sigma_y + E * H / (E + H) * 3 * eps_y, 1e-10 * sigma_y);
  // Back along the elastic line down to the reverse flow stress -(sigma_y + H alpha_peak).
  const double reverse_yield_strain = 4 * eps_y - (peak_stress + sigma_y + H * alpha_peak) / E;
  for (const double strain : path({4 * eps_y, reverse_yield_strain}, 8))
    {
      const UniaxialStress r = uniaxial_stress(law, strain, state, e);
      EXPECT_NEAR(r.stress, peak_stress - E * (4 * eps_y - strain), 1e-10 * sigma_y) << "strain " << strain;
      EXPECT_NEAR(r.state.equivalent_plastic_strain, alpha_peak, 1e-12 * eps_y) << "unloading must not flow";
      state = r.state;
      e = r.lateral_strain;
    }
}

TEST(FemJ2Plasticity, UniaxialStressCyclicMatchesExactIntegration)
{
  const double eps_y = sigma_y / E;
  const std::vector<double> cycles{0, 3 * eps_y, -3 * eps_y, 4 * eps_y, -2 * eps_y, 5 * eps_y, 0};
  check_uniaxial_stress_path(0.0, cycles);
  check_uniaxial_stress_path(15e9, cycles);
}

TEST(FemJ2Plasticity, UniaxialStrainMatchesClosedForm)
{
  // eps = diag(e, 0, 0): trial q = 2 mu e; after yield alpha = (2 mu e - sigma_y)/(3 mu + H),
  // q = sigma_y + H alpha, sigma_11 = K e + 2q/3, sigma_22 = K e - q/3.
  for (const double H : {0.0, 5e9})
    {
      const J2Plasticity law(E, nu, sigma_y, H);
      const double K = law.bulk_modulus(), mu = law.shear_modulus();
      const double e_y = sigma_y / (2 * mu);
      J2Plasticity::State state;
      for (const double e : path({0.0, 0.5 * e_y, 2 * e_y, 6 * e_y}, 5))
        {
          SymmetricTensor<2, 3> strain;
          strain[0][0] = e;
          const J2Plasticity::Response r = law.stress(strain, state);
          const double q = e <= e_y ? 2 * mu * e : sigma_y + H * (2 * mu * e - sigma_y) / (3 * mu + H);
          EXPECT_NEAR(r.stress[0][0], K * e + 2 * q / 3, 1e-10 * sigma_y) << "e = " << e;
          EXPECT_NEAR(r.stress[1][1], K * e - q / 3, 1e-10 * sigma_y);
          EXPECT_NEAR(r.stress[2][2], K * e - q / 3, 1e-10 * sigma_y);
          EXPECT_NEAR(J2Plasticity::von_mises_stress(r.stress), q, 1e-10 * sigma_y);
          state = r.state;
        }
    }
}

TEST(FemJ2Plasticity, ReturnLandsOnTheYieldSurfaceWithDeviatoricFlow)
{
  const J2Plasticity law(E, nu, sigma_y, 3e9);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(-1, 1);
  J2Plasticity::State state;
  for (int k = 0; k < 50; ++k)
    {
      SymmetricTensor<2, 3> strain;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = i; j < 3; ++j)
          strain[i][j] = 8e-3 * u(random);
      const J2Plasticity::Response r = law.stress(strain, state);
      if (r.yielding)
        EXPECT_NEAR(J2Plasticity::von_mises_stress(r.stress), law.flow_stress(r.state), 1e-12 * sigma_y);
      else
        EXPECT_LE(J2Plasticity::von_mises_stress(r.stress), law.flow_stress(state) * (1 + 1e-14));
      EXPECT_NEAR(dealii::trace(r.state.plastic_strain), 0.0, 1e-15);
      EXPECT_GE(r.state.equivalent_plastic_strain, state.equivalent_plastic_strain);
      state = r.state;
    }
}

TEST(FemJ2Plasticity, ConsistentTangentMatchesFiniteDifferences)
{
  std::mt19937 random(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int n_plastic = 0, n_elastic = 0;
  double worst = 0;
  // The third law reaches its saturation stress at alpha = 3e-3, inside the committed states'
  // range (0 - 4e-3): samples start below and on the cap, and some steps cross it.
  for (const auto &[H, saturation] : {std::pair{0.0, 0.0}, std::pair{4e9, 0.0}, std::pair{4e9, sigma_y + 4e9 * 3e-3}})
    {
      const J2Plasticity law(E, nu, sigma_y, H, saturation);
      for (int sample = 0; sample < 40; ++sample)
        {
          // A random committed state (deviatoric plastic strain, some hardening) and strain.
          J2Plasticity::State old;
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = i; j < 3; ++j)
              old.plastic_strain[i][j] = 1e-3 * u(random);
          old.plastic_strain = dealii::deviator(old.plastic_strain);
          old.equivalent_plastic_strain = 2e-3 * (1 + u(random));
          // Every fourth sample stays elastic: a small strain about the plastic one.
          const bool elastic_sample = sample % 4 == 0;
          SymmetricTensor<2, 3> strain = elastic_sample ? old.plastic_strain : SymmetricTensor<2, 3>();
          for (unsigned int i = 0; i < 3; ++i)
            for (unsigned int j = i; j < 3; ++j)
              strain[i][j] += (elastic_sample ? 2e-4 : 4e-3) * u(random);
          J2Plasticity::Tangent tangent;
          const bool yielding = law.stress_and_tangent(strain, old, tangent).yielding;
          (yielding ? n_plastic : n_elastic)++;
          const double h = 1e-9;
          double max_error = 0, max_entry = 0;
          for (unsigned int k = 0; k < 3; ++k)
            for (unsigned int l = k; l < 3; ++l)
              {
                SymmetricTensor<2, 3> plus = strain, minus = strain;
                plus[k][l] += h; // also eps_lk: the column is C_ijkl + C_ijlk
                minus[k][l] -= h;
                const SymmetricTensor<2, 3> column = (law.stress(plus, old).stress - law.stress(minus, old).stress) / (2 * h);
                for (unsigned int i = 0; i < 3; ++i)
                  for (unsigned int j = i; j < 3; ++j)
                    {
                      const double exact = tangent[i][j][k][l] * (k == l ? 1.0 : 2.0);
                      max_error = std::max(max_error, std::abs(column[i][j] - exact));
                      max_entry = std::max(max_entry, std::abs(exact));
                    }
              }
          EXPECT_LT(max_error / max_entry, 1e-6) << "H = " << H << ", saturation " << saturation << ", sample "
                                                 << sample << (yielding ? " (plastic)" : " (elastic)");
          worst = std::max(worst, max_error / max_entry);
        }
    }
  std::cout << "[ measured ] consistent tangent vs central differences: largest relative error " << worst << std::endl;
  EXPECT_GT(n_plastic, 20) << "the samples must exercise the plastic branch";
  EXPECT_GT(n_elastic, 0);
}

TEST(FemJ2Plasticity, RejectsNonPhysicalParameters)
{
  EXPECT_THROW(J2Plasticity(-1, 0.3, sigma_y, 0), std::invalid_argument);
  EXPECT_THROW(J2Plasticity(E, 0.5, sigma_y, 0), std::invalid_argument);
  EXPECT_THROW(J2Plasticity(E, 0.3, 0, 0), std::invalid_argument);
  EXPECT_THROW(J2Plasticity(E, 0.3, sigma_y, -1), std::invalid_argument);
  EXPECT_THROW(J2Plasticity(E, 0.3, sigma_y, 1e9, 0.9 * sigma_y), std::invalid_argument); // cap below yield
}
