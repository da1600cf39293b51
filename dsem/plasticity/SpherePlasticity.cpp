#include "dsem/plasticity/SpherePlasticity.h"

#include "dsem/bonds/CellTerms.h"

#include <Eigen/Dense>

#include <cmath>
#include <limits>

#include <map>
#include <stdexcept>

namespace dsem
{
  namespace
  {
    constexpr int nd = CubicLattice::n_directions;
    constexpr int n_slots = 2 * nd;
    using Weights = std::array<std::array<double, n_slots>, 3>;

    // Least-squares weights of the gradient for the bonds present in `mask` (bit b: slot b, the
    // bond vector X_b = +-L e_d). Basis: x, y, z, then quadratic terms added one by one while
    // the design matrix keeps full column rank (relative singular value > 1e-8). A neighbourhood
    // spanning less than 3D falls back to the pseudo-inverse of sum X (x) X: no strain across it.
    Weights fit_weights(std::uint32_t mask, double L)
    {
      std::vector<Eigen::Vector3d> X; // in units of L
      std::vector<int> slot;
      for (int b = 0; b < n_slots; ++b)
        if (mask & (1u << b))
          {
            const auto &e = CubicLattice::directions()[b % nd];
            const double sign = b < nd ? 1.0 : -1.0;
            X.emplace_back(sign * e[0], sign * e[1], sign * e[2]);
            slot.push_back(b);
          }
      Weights w{};
      if (X.empty())
        return w;
      auto basis = [](const Eigen::Vector3d &x, int term) {
        switch (term)
          {
            case 0: case 1: case 2: return x[term];
            case 3: return x[0] * x[2];
            case 4: return x[1] * x[2];
            case 5: return x[0] * x[1];
            default: return x[term - 6] * x[term - 6];
          }
      };
      auto design = [&](const std::vector<int> &terms) {
        Eigen::MatrixXd A(X.size(), terms.size());
        for (std::size_t i = 0; i < X.size(); ++i)
          for (std::size_t k = 0; k < terms.size(); ++k)
            A(i, k) = basis(X[i], terms[k]);
        return A;
      };
      auto full_rank = [](const Eigen::MatrixXd &A) {
        if (A.rows() < A.cols())
          return false;
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
        const auto &sv = svd.singularValues();
        return sv[sv.size() - 1] > 1e-8 * sv[0];
      };
      std::vector<int> terms{0, 1, 2};
      if (!full_rank(design(terms)))
        {
          Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
          for (const auto &x : X)
            A += x * x.transpose();
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
          Eigen::Matrix3d inv = Eigen::Matrix3d::Zero();
          const double largest = eig.eigenvalues().cwiseAbs().maxCoeff();
          for (int k = 0; k < 3; ++k)
            if (eig.eigenvalues()[k] > 1e-10 * largest)
              inv += eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose() / eig.eigenvalues()[k];
          for (std::size_t i = 0; i < X.size(); ++i)
            {
              const Eigen::Vector3d g = inv * X[i];
              for (int c = 0; c < 3; ++c)
                w[c][slot[i]] = g[c] / L;
            }
          return w;
        }
      for (int term = 3; term < 9; ++term)
        {
          terms.push_back(term);
          if (!full_rank(design(terms)))
            terms.pop_back();
        }
      const Eigen::MatrixXd A = design(terms);
      // Rows 0-2 of (A^T A)^-1 A^T: the gradient's weights per bond.
      const Eigen::MatrixXd P = (A.transpose() * A).ldlt().solve(A.transpose());
      for (std::size_t i = 0; i < X.size(); ++i)
        for (int c = 0; c < 3; ++c)
          w[c][slot[i]] = P(c, i) / L;
      return w;
    }

    // Bit c set when no bond of the pattern `mask` has a positive c component, or none a negative
    // one: the neighbourhood is one-sided along axis c.
    std::uint8_t one_sided_axes(std::uint32_t mask)
    {
      bool positive[3] = {false, false, false}, negative[3] = {false, false, false};
      for (int b = 0; b < n_slots; ++b)
        if (mask & (1u << b))
          {
            const auto &e = CubicLattice::directions()[b % nd];
            const int sign = b < nd ? 1 : -1;
            for (int c = 0; c < 3; ++c)
              {
                positive[c] = positive[c] || sign * e[c] > 0;
                negative[c] = negative[c] || sign * e[c] < 0;
              }
          }
      std::uint8_t axes = 0;
      for (int c = 0; c < 3; ++c)
        if (mask != 0 && !(positive[c] && negative[c]))
          axes |= static_cast<std::uint8_t>(1u << c);
      return axes;
    }

    // The return with sigma_cc = 0 for the axes c in `axes`: their normal strains E_cc are the
    // unknowns (the other components are the fitted ones). The elastic predictor solves the
    // linear condition exactly; when the sphere flows, Newton on the consistent tangent of the
    // radial return (Simo & Hughes 1998, box 3.2) converges in a few iterations.
    double free_face_update(const J2ReturnMapping &law, J2ReturnMapping::Symmetric e, std::uint8_t axes,
                            const J2ReturnMapping::Symmetric &p_old, double alpha_old, J2ReturnMapping::Symmetric &p_new,
                            double &alpha_new)
    {
      const double lambda = law.lambda(), mu = law.mu();
      int free[3] = {0, 0, 0}, k = 0;
      double known = 0; // trace of the elastic strain over the fitted normal components
      for (int c = 0; c < 3; ++c)
        if (axes & (1u << c))
          free[k++] = c;
        else
          known += e[c] - p_old[c];
      // Elastic: lambda (known + k x) + 2 mu x = 0 for the elastic normal strain x of every free axis.
      const double x = -lambda * known / (k * lambda + 2 * mu);
      for (int i = 0; i < k; ++i)
        e[free[i]] = p_old[free[i]] + x;
      J2ReturnMapping::Symmetric sigma;
      double d_gamma = law.update(e, p_old, alpha_old, p_new, alpha_new, sigma);
      if (d_gamma == 0)
        return 0;
      const double tolerance = 1e-12 * law.yield_stress(alpha_old);
      for (int iteration = 0; iteration < 30; ++iteration)
        {
          double r[3], worst = 0;
          for (int i = 0; i < k; ++i)
            r[i] = sigma[free[i]], worst = std::max(worst, std::abs(r[i]));
          if (worst <= tolerance)
            break;
          // Consistent tangent d sigma_ii / d e_jj: kappa + 2 mu theta (delta_ij - 1/3) - 2 mu
          // theta_bar n_ii n_jj, n the unit deviatoric trial direction.
          const J2ReturnMapping::Symmetric trial = law.stress(e, p_old);
          const double p = J2ReturnMapping::trace(trial) / 3;
          J2ReturnMapping::Symmetric s = trial;
          for (int c = 0; c < 3; ++c)
            s[c] -= p;
          const double norm = std::sqrt(J2ReturnMapping::contract(s, s));
          const double q = std::sqrt(1.5) * norm;
          const double theta = d_gamma > 0 ? 1 - 3 * mu * d_gamma / q : 1.0;
          const double H = law.hardening_slope(alpha_new);
          const double theta_bar = d_gamma > 0 ? 1 / (1 + H / (3 * mu)) - (1 - theta) : 0.0;
          const double kappa = lambda + 2 * mu / 3;
          auto newton_step = [&](double th, double th_bar) {
            // Rows and columns beyond k are a multiple of the identity with a zero right-hand side.
            const double scale = kappa + 2 * mu;
            Eigen::Matrix3d J = scale * Eigen::Matrix3d::Identity();
            Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
            for (int i = 0; i < k && i < 3; ++i)
              {
                rhs[i] = -r[i];
                for (int j = 0; j < k && j < 3; ++j)
                  J(i, j) = kappa + 2 * mu * th * ((i == j ? 1.0 : 0.0) - 1.0 / 3) -
                            2 * mu * th_bar * (s[free[i]] / norm) * (s[free[j]] / norm);
              }
            const double det = J.determinant();
            return std::abs(det) > 1e-10 * scale * scale * scale ? Eigen::Vector3d(J.partialPivLu().solve(rhs))
                                                                  : Eigen::Vector3d::Constant(NAN);
          };
          // A corner sphere (three free axes) of a perfectly plastic body whose deviator lies in
          // the normal components has a singular tangent there: the elastic one still converges.
          Eigen::Vector3d step = newton_step(theta, theta_bar);
          if (!step.allFinite())
            step = newton_step(1.0, 0.0);
          for (int i = 0; i < k; ++i)
            e[free[i]] += step[i];
          d_gamma = law.update(e, p_old, alpha_old, p_new, alpha_new, sigma);
        }
      return d_gamma;
    }

    // Adds t/2 I to a plastic Green-Lagrange strain p so that det(I + 2 p) = 1: a plastic
    // deformation that keeps the volume at any size. The radial return's flow is trace-free,
    // which keeps the volume only to first order (det(I + 2 p) = 1 - 3a^2 + ... for a uniaxial
    // p = a diag(1, -1/2, -1/2): 3% of volume lost at 15% strain, which the lattice's
    // volumetric term then resisted as if it were elastic). t solves the cubic
    // det(M + t I) = t^3 + I1 t^2 + I2 t + I3 = 1 (M = I + 2 p) by Newton from 0.
    void make_isochoric(J2ReturnMapping::Symmetric &p)
    {
      const double m[6] = {1 + 2 * p[0], 1 + 2 * p[1], 1 + 2 * p[2], 2 * p[3], 2 * p[4], 2 * p[5]};
      const double I1 = m[0] + m[1] + m[2];
      const double I2 = m[0] * m[1] + m[1] * m[2] + m[0] * m[2] - m[3] * m[3] - m[4] * m[4] - m[5] * m[5];
      const double I3 = m[0] * (m[1] * m[2] - m[3] * m[3]) - m[5] * (m[5] * m[2] - m[3] * m[4]) +
                        m[4] * (m[5] * m[3] - m[1] * m[4]);
      // The flow leaves det M - 1 of second order, so Newton lands within rounding in one or
      // two steps: it stops there (|f| at the rounding of the O(1) invariants), not after a
      // fixed four.
      double t = 0;
      for (int it = 0; it < 4; ++it)
        {
          const double f = ((t + I1) * t + I2) * t + I3 - 1;
          if (std::abs(f) <= 8 * std::numeric_limits<double>::epsilon())
            break;
          const double df = (3 * t + 2 * I1) * t + I2;
          t -= f / df;
        }
      for (int c = 0; c < 3; ++c)
        p[c] += 0.5 * t;
    }
  } // namespace

  SpherePlasticity::SpherePlasticity(const CubicLattice &lattice, const Material &m)
    : lattice_(lattice), law_(m)
  {
    // The bond directions' X X depend on the spacing only, not on which bonds exist.
    const double L = lattice_.spacing();
    for (int d = 0; d < nd; ++d)
      {
        const auto &e = CubicLattice::directions()[d];
        const double X[3] = {L * e[0], L * e[1], L * e[2]};
        direction_products_[d] = {X[0] * X[0], X[1] * X[1], X[2] * X[2], 2 * X[1] * X[2], 2 * X[0] * X[2],
                                  2 * X[0] * X[1], L * L * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2])};
      }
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
    weights_.clear();
    one_sided_.clear();
    bond_masks_.clear();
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
            if (weights_.size() >= 65535)
              throw std::runtime_error("too many distinct sphere neighbourhoods");
            it = known.emplace(mask, static_cast<std::uint16_t>(weights_.size())).first;
            weights_.push_back(fit_weights(mask, L));
            one_sided_.push_back(one_sided_axes(mask));
            bond_masks_.push_back(mask);
          }
        pattern_[s] = it->second;
      }
    const int nx = lattice_.n()[0];
    const std::size_t n_rows = n / nx;
    empty_row_.assign(n_rows, 0);
    if (lattice_.has_empty_sites())
      for (std::size_t r = 0; r < n_rows; ++r)
        {
          bool all = true;
          for (int i = 0; i < nx && all; ++i)
            all = lattice_.is_empty_site(r * nx + i);
          empty_row_[r] = all ? 1 : 0;
        }
    update_free_axes();
  }

  void SpherePlasticity::set_free_faces(const std::vector<std::uint8_t> &constrained_flags, bool enabled)
  {
    if (enabled && constrained_flags.size() != 3 * lattice_.n_spheres())
      throw std::invalid_argument("SpherePlasticity::set_free_faces: one flag per dof expected");
    constrained_ = enabled ? constrained_flags : std::vector<std::uint8_t>{};
    update_free_axes();
  }

  void SpherePlasticity::update_free_axes()
  {
    free_axes_.clear();
    if (constrained_.empty())
      return;
    const std::size_t n = lattice_.n_spheres();
    free_axes_.assign(n, 0);
    for (std::size_t s = 0; s < n; ++s)
      {
        if (lattice_.is_empty_site(s))
          continue;
        std::uint8_t axes = one_sided_[pattern_[s]];
        for (int c = 0; c < 3; ++c)
          if (constrained_[3 * s + c])
            axes &= static_cast<std::uint8_t>(~(1u << c));
        free_axes_[s] = axes;
      }
  }

  void SpherePlasticity::strains(const VectorField &u, std::vector<double> &strain) const
  {
    // Row by row (lattice rows along x), one loop per bond direction, so that the loops vectorise:
    // G held as nine arrays G[3a + c], the weights looked up through each sphere's pattern. An
    // absent bond needs no test: both of its slots have zero weight.
    const std::size_t n = lattice_.n_spheres();
    const int nx = lattice_.n()[0], ny = lattice_.n()[1], nz = lattice_.n()[2];
    gradients_.assign(9 * n, 0.0);
    double *G[9];
    for (int k = 0; k < 9; ++k)
      G[k] = gradients_.data() + k * n;
    const std::uint16_t *pattern = pattern_.data();
    const double *W = weights_.empty() ? nullptr : weights_[0][0].data(); // pattern p: W[p 3 S + c S + slot]
    constexpr int S = n_bond_slots;
    const double *ux = u.x.data(), *uy = u.y.data(), *uz = u.z.data();
    const long n_rows = static_cast<long>(ny) * nz;
    strain.resize(6 * n);
    double *out = strain.data();
    // Bond d of sphere s feeds the forward slot d of s and the backward slot nd + d of its
    // neighbour t. The forward slots first, rows in parallel (a row writes only its own spheres);
    // then the backward slots one direction at a time (a direction maps distinct rows to
    // distinct rows). Every G entry sums its terms in the same order on any number of threads.
    // A row of empty sites (a void) has no bonds: its gradients stay zero, and its bonds' loops
    // are skipped (from it and into it).
#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (long r = 0; r < n_rows; ++r)
        {
          if (empty_row_[r])
            continue;
          const int j = static_cast<int>(r % ny), kz = static_cast<int>(r / ny);
          const std::size_t row = static_cast<std::size_t>(nx) * r;
          for (int d = 0; d < nd; ++d)
            {
              const auto &e = CubicLattice::directions()[d];
              if (j + e[1] < 0 || j + e[1] >= ny || kz + e[2] < 0 || kz + e[2] >= nz ||
                  empty_row_[r + e[1] + static_cast<long>(ny) * e[2]])
                continue;
              const std::ptrdiff_t off = lattice_.offset(d);
              const int count = nx - e[0];
#pragma omp simd
              for (int i = 0; i < count; ++i)
                {
                  const std::size_t s = row + i, t = s + off;
                  const double du[3] = {ux[t] - ux[s], uy[t] - uy[s], uz[t] - uz[s]};
                  const double *w = W + 3 * S * pattern[s] + d;
                  for (int a = 0; a < 3; ++a)
                    for (int c = 0; c < 3; ++c)
                      G[3 * a + c][s] += du[a] * w[c * S];
                }
            }
        }
      for (int d = 0; d < nd; ++d)
        {
          const auto &e = CubicLattice::directions()[d];
          const std::ptrdiff_t off = lattice_.offset(d);
          const int count = nx - e[0];
#pragma omp for schedule(static)
          for (long r = 0; r < n_rows; ++r)
            {
              const int j = static_cast<int>(r % ny), kz = static_cast<int>(r / ny);
              if (j + e[1] < 0 || j + e[1] >= ny || kz + e[2] < 0 || kz + e[2] >= nz || empty_row_[r] ||
                  empty_row_[r + e[1] + static_cast<long>(ny) * e[2]])
                continue;
              const std::size_t row = static_cast<std::size_t>(nx) * r;
#pragma omp simd
              for (int i = 0; i < count; ++i)
                {
                  const std::size_t s = row + i, t = s + off;
                  const double du[3] = {ux[t] - ux[s], uy[t] - uy[s], uz[t] - uz[s]};
                  const double *w = W + 3 * S * pattern[t] + nd + d;
                  for (int a = 0; a < 3; ++a)
                    for (int c = 0; c < 3; ++c)
                      G[3 * a + c][t] -= du[a] * w[c * S];
                }
            }
        }
#pragma omp for simd schedule(static)
      for (std::size_t s = 0; s < n; ++s)
        {
          double g[9];
          for (int k = 0; k < 9; ++k)
            g[k] = G[k][s];
          auto E = [&g](int I, int J) {
            return 0.5 * (g[3 * I + J] + g[3 * J + I] + g[I] * g[J] + g[3 + I] * g[3 + J] + g[6 + I] * g[6 + J]);
          };
          double *e = out + 6 * s;
          e[0] = E(0, 0), e[1] = E(1, 1), e[2] = E(2, 2), e[3] = E(1, 2), e[4] = E(0, 2), e[5] = E(0, 1);
        }
    }
  }

  std::size_t SpherePlasticity::return_map(const VectorField &u, const LatticeState &committed, LatticeState &trial) const
  {
    const std::size_t n = lattice_.n_spheres();
    std::vector<double> strain;
    strains(u, strain);
    trial.plastic_strain = committed.plastic_strain;
    trial.equivalent_plastic_strain = committed.equivalent_plastic_strain;
    std::size_t n_flowing = 0;
    // Each sphere on its own: spheres in parallel.
#pragma omp parallel for schedule(static) reduction(+ : n_flowing)
    for (std::size_t s = 0; s < n; ++s)
      {
        if (lattice_.is_empty_site(s))
          continue; // no sphere: its strains stay zero
        J2ReturnMapping::Symmetric e, p_old, p_new, sigma;
        for (int c = 0; c < 6; ++c)
          e[c] = strain[6 * s + c], p_old[c] = committed.plastic_strain[6 * s + c];
        double alpha = 0;
        const std::uint8_t axes = free_axes_.empty() ? 0 : free_axes_[s];
        const double d_gamma =
          axes ? free_face_update(law_, e, axes, p_old, committed.equivalent_plastic_strain[s], p_new, alpha)
               : law_.update(e, p_old, committed.equivalent_plastic_strain[s], p_new, alpha, sigma);
        if (d_gamma == 0)
          continue;
        make_isochoric(p_new);
        for (int c = 0; c < 6; ++c)
          trial.plastic_strain[6 * s + c] = p_new[c];
        trial.equivalent_plastic_strain[s] = alpha;
        ++n_flowing;
      }
    return n_flowing;
  }

  double SpherePlasticity::lattice_flow(std::size_t s, const double *conjugate, double volume, const double *P,
                                        double N[6]) const
  {
    if (lattice_.is_empty_site(s) || !(volume > 0))
      return 0;
    // The stress that flows: the conjugate less its pressure. At a plastic strain p the pressure
    // of the lattice's conjugate (Lagrangian) lies along C_p^-1, C_p = I + 2 p, not along I: its
    // projection onto the plastic strains that keep the volume to first order (C_p^-1 : dp = 0,
    // det C_p stays 1) is the deviator in that metric. Flowing along it releases energy,
    // conjugate : dp = |projection|^2 >= 0, and leaves make_isochoric only a second-order
    // correction. (The plain deviator is isochoric only at p = 0; its first-order volume
    // change, taken back by make_isochoric along I, worked against the springs' pressure and
    // created energy in the tube's hinges at plastic strains near 1.) At p = 0 both are the
    // deviator, and q its von Mises stress.
    // C_p^-1 is the adjugate over det C_p, and the projection (A : t / A : A) A is the same for
    // any multiple A of C_p^-1: the adjugate serves, without the determinant and the division.
    const double *p = P + 6 * s;
    const double c00 = 1 + 2 * p[0], c11 = 1 + 2 * p[1], c22 = 1 + 2 * p[2], c12 = 2 * p[3], c02 = 2 * p[4],
                 c01 = 2 * p[5];
    const double adjugate[6] = {c11 * c22 - c12 * c12, c00 * c22 - c02 * c02, c00 * c11 - c01 * c01,
                                c01 * c02 - c00 * c12, c01 * c12 - c11 * c02, c02 * c12 - c22 * c01};
    const double *t = conjugate + 6 * s;
    const double along = J2ReturnMapping::contract(adjugate, t) / J2ReturnMapping::contract(adjugate, adjugate);
    double D[6];
    for (int c = 0; c < 6; ++c)
      D[c] = t[c] - along * adjugate[c];
    const double q = std::sqrt(1.5 * J2ReturnMapping::contract(D, D)) / volume;
    if (!(q > 0))
      return 0;
    for (int c = 0; c < 6; ++c)
      N[c] = 1.5 * D[c] / (q * volume);
    return q;
  }

  double SpherePlasticity::flow_modulus(std::size_t s, const double N[6], double volume,
                                        const LatticeStiffness &stiffness, const double *P) const
  {
    // N : K : N. A bond of rest length l_p = sqrt(l0^2 + 2 X . p_bar X) (InternalForce) whose two
    // spheres flow by d_gamma N loses the elastic elongation d_gamma X . N X / l_p, and the
    // conjugate of each sphere falls by kn (X . N X)^2 / (2 l_p^2) per unit d_gamma.
    // The bonds present from the sphere's neighbourhood pattern (the same tests as
    // lattice_.has_bond and lattice_.inside, made once in rebuild(), not per call).
    const std::uint32_t mask = bond_masks_[pattern_[s]];
    double K = 0;
    for (int d = 0; d < nd; ++d)
      {
        const double *XX = direction_products_[d].data(); // X X of the bond, L^2 included
        double XNX = 0;
        for (int c = 0; c < 6; ++c)
          XNX += XX[c] * N[c];
        auto term = [&](std::size_t first, std::size_t second) -> double {
          const double kn = stiffness.normal(first, d);
          if (kn == 0)
            return 0.0;
          double XpX = 0; // X . p_bar X
          for (int c = 0; c < 6; ++c)
            XpX += 0.5 * XX[c] * (P[6 * first + c] + P[6 * second + c]);
          return kn * XNX * XNX / (2 * (XX[6] + 2 * XpX));
        };
        if (mask & (1u << d))
          K += term(s, s + lattice_.offset(d));
        if (mask & (1u << (nd + d)))
          K += term(s - lattice_.offset(d), s);
      }
    if (stiffness.has_cell_tangential())
      {
        // A tangential cell term sees the mean plastic strain of its 8 corners: a corner's share
        // of the cell's stiffness along N under uniform flow is 1/8 of it.
        const double M[3][3] = {{N[0], N[5], N[4]}, {N[5], N[1], N[3]}, {N[4], N[3], N[2]}};
        const auto g = lattice_.grid_index(s);
        for (int a = 0; a < 8; ++a)
          {
            const int i = g[0] - (a & 1), j = g[1] - ((a >> 1) & 1), k = g[2] - ((a >> 2) & 1);
            if (!lattice_.inside(i, j, k))
              continue;
            const std::size_t cell = lattice_.index(i, j, k);
            if (!stiffness.cell_codes()[cell])
              continue;
            const auto &c = stiffness.cell_tangential(cell);
            for (int d = 0; d < nd; ++d)
              {
                if (c[d] == 0)
                  continue;
                const auto &m = CellTerms::unit_directions()[d];
                double Mn[3];
                for (int r = 0; r < 3; ++r)
                  Mn[r] = M[r][0] * m[0] + M[r][1] * m[1] + M[r][2] * m[2];
                const double nMn = m[0] * Mn[0] + m[1] * Mn[1] + m[2] * Mn[2];
                K += c[d] * (Mn[0] * Mn[0] + Mn[1] * Mn[1] + Mn[2] * Mn[2] - nMn * nMn) / 8;
              }
          }
      }
    return K / (3 * volume); // the continuum's N : C : N is 3 mu
  }

  void SpherePlasticity::clear_conjugate(std::vector<double> &conjugate) const
  {
    const std::size_t n = lattice_.n_spheres(), nx = static_cast<std::size_t>(lattice_.n()[0]);
    if (conjugate.size() != 6 * n)
      {
        conjugate.assign(6 * n, 0.0);
        return;
      }
    for (std::size_t row = 0; row < n / nx; ++row)
      if (!empty_row_[row])
        std::fill(conjugate.begin() + 6 * row * nx, conjugate.begin() + 6 * (row + 1) * nx, 0.0);
  }

  std::vector<double> SpherePlasticity::lattice_von_mises(const std::vector<double> &conjugate,
                                                          const std::vector<double> &volume,
                                                          const LatticeState &state) const
  {
    std::vector<double> q(lattice_.n_spheres());
    double N[6];
    for (std::size_t s = 0; s < q.size(); ++s)
      q[s] = lattice_flow(s, conjugate.data(), volume[s], state.plastic_strain.data(), N);
    return q;
  }

  std::size_t SpherePlasticity::return_on_lattice_stress(const std::vector<double> &conjugate,
                                                         const std::vector<double> &volume,
                                                         const LatticeStiffness &stiffness,
                                                         const LatticeState &from, LatticeState &to,
                                                         double tolerance) const
  {
    if (stiffness.model() != StiffnessModel::objective)
      throw std::invalid_argument("SpherePlasticity: the return on the lattice's stress needs objective springs");
    const std::size_t n = lattice_.n_spheres();
    const std::size_t nx = static_cast<std::size_t>(lattice_.n()[0]), n_rows = n / nx;
    // Rows of empty sites (a tube's bore: most of its lattice) are skipped, in the copy as in
    // the return: their plastic strains are zero in every state (nothing flows there), so a
    // `to` of the right size already holds them.
    const bool copy_all = to.plastic_strain.size() != from.plastic_strain.size() ||
                          to.equivalent_plastic_strain.size() != from.equivalent_plastic_strain.size();
    if (copy_all)
      {
        to.plastic_strain = from.plastic_strain;
        to.equivalent_plastic_strain = from.equivalent_plastic_strain;
      }
    const double *P = from.plastic_strain.data();
    std::size_t n_flowing = 0;
#pragma omp parallel for schedule(static) reduction(+ : n_flowing)
    for (std::size_t row = 0; row < n_rows; ++row)
      {
        if (empty_row_[row])
          continue;
        const std::size_t first = row * nx;
        if (!copy_all)
          {
            std::copy(P + 6 * first, P + 6 * (first + nx), to.plastic_strain.data() + 6 * first);
            std::copy(from.equivalent_plastic_strain.data() + first, from.equivalent_plastic_strain.data() + first + nx,
                      to.equivalent_plastic_strain.data() + first);
          }
        for (std::size_t s = first; s < first + nx; ++s)
          n_flowing += return_sphere_on_lattice_stress(s, conjugate, volume, stiffness, from, to, tolerance);
      }
    return n_flowing;
  }

  bool SpherePlasticity::return_sphere_on_lattice_stress(std::size_t s, const std::vector<double> &conjugate,
                                                         const std::vector<double> &volume,
                                                         const LatticeStiffness &stiffness, const LatticeState &from,
                                                         LatticeState &to, double tolerance) const
  {
    const double *P = from.plastic_strain.data();
    double N[6];
    const double q = lattice_flow(s, conjugate.data(), volume[s], P, N);
    const double alpha = from.equivalent_plastic_strain[s];
    if (q <= (1 + tolerance) * law_.yield_stress(alpha))
      return false; // within the yield surface
    // The modulus (a pass over the sphere's bonds) only for the spheres that flow: computed for
    // every sphere it was most of the return's time.
    const double modulus = flow_modulus(s, N, volume[s], stiffness, P);
    if (!(modulus > 0))
      return false; // no spring resists the flow
    const double d_gamma = law_.plastic_multiplier(q, alpha, modulus);
    J2ReturnMapping::Symmetric p;
    for (int c = 0; c < 6; ++c)
      p[c] = P[6 * s + c] + d_gamma * N[c];
    make_isochoric(p);
    for (int c = 0; c < 6; ++c)
      to.plastic_strain[6 * s + c] = p[c];
    to.equivalent_plastic_strain[s] = alpha + d_gamma;
    return true;
  }


  std::size_t SpherePlasticity::refuse_energy_raising_flow(const std::vector<double> &conjugate,
                                                           const LatticeState &committed, LatticeState &trial) const
  {
    std::size_t n_flowing = 0;
    for (std::size_t s = 0; s < lattice_.n_spheres(); ++s)
      {
        if (trial.equivalent_plastic_strain[s] == committed.equivalent_plastic_strain[s])
          continue;
        double dp[6];
        for (int c = 0; c < 6; ++c)
          dp[c] = trial.plastic_strain[6 * s + c] - committed.plastic_strain[6 * s + c];
        if (J2ReturnMapping::contract(&conjugate[6 * s], dp) >= 0)
          {
            ++n_flowing;
            continue;
          }
        for (int c = 0; c < 6; ++c)
          trial.plastic_strain[6 * s + c] = committed.plastic_strain[6 * s + c];
        trial.equivalent_plastic_strain[s] = committed.equivalent_plastic_strain[s];
      }
    return n_flowing;
  }
} // namespace dsem
