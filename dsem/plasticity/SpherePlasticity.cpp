#include "dsem/plasticity/SpherePlasticity.h"

#include <Eigen/Dense>

#include <map>
#include <stdexcept>

namespace dsem
{
  namespace
  {
    constexpr int nd = CubicLattice::n_directions;
  }

  SpherePlasticity::SpherePlasticity(const CubicLattice &lattice, const Material &m)
    : lattice_(lattice), law_(m.young_modulus, m.poisson_ratio, m.yield_stress, m.hardening_modulus)
  {
    rebuild();
  }

  void SpherePlasticity::initialize(LatticeState &state) const
  {
    state.plastic_strain.assign(6 * lattice_.n_spheres(), 0.0);
    state.equivalent_plastic_strain.assign(lattice_.n_spheres(), 0.0);
  }

  void SpherePlasticity::rebuild()
  {
    const std::size_t n = lattice_.n_spheres();
    const double L = lattice_.spacing();
    pattern_.assign(n, 0);
    inverse_.clear();
    std::map<std::uint32_t, std::uint16_t> known;
    for (std::size_t s = 0; s < n; ++s)
      {
        // Bit d: forward bond d; bit 9 + d: backward bond d.
        std::uint32_t mask = 0;
        const auto g = lattice_.grid_index(s);
        for (int d = 0; d < nd; ++d)
          {
            if (lattice_.has_bond(s, d))
              mask |= 1u << d;
            const auto &e = CubicLattice::directions()[d];
            if (lattice_.inside(g[0] - e[0], g[1] - e[1], g[2] - e[2]) && lattice_.has_bond(s - lattice_.offset(d), d))
              mask |= 1u << (nd + d);
          }
        auto it = known.find(mask);
        if (it == known.end())
          {
            Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
            for (int b = 0; b < 2 * nd; ++b)
              if (mask & (1u << b))
                {
                  const auto &e = CubicLattice::directions()[b % nd];
                  const Eigen::Vector3d X(L * e[0], L * e[1], L * e[2]);
                  A += X * X.transpose();
                }
            // Pseudo-inverse: a sphere whose bonds span less than 3D gets no strain across them.
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
            Eigen::Matrix3d inv = Eigen::Matrix3d::Zero();
            const double largest = eig.eigenvalues().cwiseAbs().maxCoeff();
            for (int k = 0; k < 3; ++k)
              if (eig.eigenvalues()[k] > 1e-10 * largest)
                inv += eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose() / eig.eigenvalues()[k];
            std::array<double, 9> entries;
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j < 3; ++j)
                entries[3 * i + j] = inv(i, j);
            if (inverse_.size() >= 65535)
              throw std::runtime_error("too many distinct sphere neighbourhoods");
            it = known.emplace(mask, static_cast<std::uint16_t>(inverse_.size())).first;
            inverse_.push_back(entries);
          }
        pattern_[s] = it->second;
      }
  }

  void SpherePlasticity::strains(const VectorField &u, std::vector<double> &strain) const
  {
    const std::size_t n = lattice_.n_spheres();
    const double L = lattice_.spacing();
    std::vector<double> B(9 * n, 0.0); // sum_b (u_j - u_i) (x) X_ij, the same for both ends
    for (std::size_t s = 0; s < n; ++s)
      for (int d = 0; d < nd; ++d)
        {
          if (!lattice_.has_bond(s, d))
            continue;
          const std::size_t j = s + lattice_.offset(d);
          const auto &e = CubicLattice::directions()[d];
          const double du[3] = {u.x[j] - u.x[s], u.y[j] - u.y[s], u.z[j] - u.z[s]};
          const double X[3] = {L * e[0], L * e[1], L * e[2]};
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
              {
                const double v = du[a] * X[b];
                B[9 * s + 3 * a + b] += v;
                B[9 * j + 3 * a + b] += v;
              }
        }
    strain.assign(6 * n, 0.0);
    for (std::size_t s = 0; s < n; ++s)
      {
        const auto &inv = inverse_[pattern_[s]];
        double G[3][3];
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            G[a][b] = B[9 * s + 3 * a] * inv[b] + B[9 * s + 3 * a + 1] * inv[3 + b] + B[9 * s + 3 * a + 2] * inv[6 + b];
        auto E = [&](int I, int J) {
          return 0.5 * (G[I][J] + G[J][I] + G[0][I] * G[0][J] + G[1][I] * G[1][J] + G[2][I] * G[2][J]);
        };
        double *e = &strain[6 * s];
        e[0] = E(0, 0), e[1] = E(1, 1), e[2] = E(2, 2), e[3] = E(1, 2), e[4] = E(0, 2), e[5] = E(0, 1);
      }
  }

  double SpherePlasticity::return_map(const VectorField &u, const LatticeState &committed, LatticeState &trial,
                                      const std::vector<double> &volume) const
  {
    const std::size_t n = lattice_.n_spheres();
    std::vector<double> strain;
    strains(u, strain);
    trial.plastic_strain.resize(6 * n);
    trial.equivalent_plastic_strain.resize(n);
    double work = 0;
    for (std::size_t s = 0; s < n; ++s)
      {
        J2ReturnMapping::Symmetric e, p_old, p_new, sigma;
        for (int c = 0; c < 6; ++c)
          e[c] = strain[6 * s + c], p_old[c] = committed.plastic_strain[6 * s + c];
        double alpha = 0;
        const double d_gamma =
          law_.update(e, p_old, committed.equivalent_plastic_strain[s], p_new, alpha, sigma);
        for (int c = 0; c < 6; ++c)
          trial.plastic_strain[6 * s + c] = p_new[c];
        trial.equivalent_plastic_strain[s] = alpha;
        if (d_gamma > 0)
          {
            J2ReturnMapping::Symmetric dp;
            for (int c = 0; c < 6; ++c)
              dp[c] = p_new[c] - p_old[c];
            work += volume[s] * J2ReturnMapping::contract(sigma, dp);
          }
      }
    trial.plastic_work = committed.plastic_work + work;
    return work;
  }
} // namespace dsem
