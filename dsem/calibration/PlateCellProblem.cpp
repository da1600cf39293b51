#include "dsem/calibration/PlateCellProblem.h"

#include "dsem/lattice/CubicLattice.h"

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <stdexcept>

namespace dsem
{
  namespace
  {
    // Accumulates a quadratic 1/2 v^T H v + g^T v + c from terms 1/2 k (a . v + b)^2.
    struct Quadratic
    {
      Eigen::MatrixXd H;
      Eigen::VectorXd g;
      double c = 0;
      explicit Quadratic(long n) : H(Eigen::MatrixXd::Zero(n, n)), g(Eigen::VectorXd::Zero(n)) {}
      void add(double k, const Eigen::VectorXd &a, double b)
      {
        H += k * a * a.transpose();
        g += k * b * a;
        c += 0.5 * k * b * b;
      }
      double minimum() const
      {
        // H is singular (free translations); its pseudo-inverse gives the minimum.
        const Eigen::VectorXd v = H.completeOrthogonalDecomposition().solve(-g);
        return 0.5 * v.dot(H * v) + g.dot(v) + c;
      }
    };
  } // namespace

  PlateCellProblem::PlateCellProblem(unsigned int n_layers, double spacing, const SpringConstants &springs, double E,
                                     double nu)
    : n_layers_(n_layers), L_(spacing), k_(springs), E_(E), nu_(nu)
  {
    if (n_layers < 2)
      throw std::invalid_argument("a plate needs at least 2 sphere layers");
  }

  double PlateCellProblem::continuum_membrane_stiffness() const
  {
    return E_ * (n_layers_ - 1) * L_ / (1 - nu_ * nu_);
  }

  double PlateCellProblem::continuum_bending_stiffness() const
  {
    const double t = (n_layers_ - 1) * L_;
    return E_ * t * t * t / (12 * (1 - nu_ * nu_));
  }

  double PlateCellProblem::energy_per_area(const std::array<double, 3> &a, const std::array<double, 3> &b,
                                           const Factors &factors) const
  {
    const int m = static_cast<int>(n_layers_);
    const double L = L_, t = (m - 1) * L;
    auto z_of = [&](double layer) { return layer * L - 0.5 * t; };
    // Unknowns: displacement v_k (3 components) of each layer, uniform in x and y.
    Quadratic q(3 * m);
    // In-plane strain tensor at height z (xx, yy, xy).
    auto strain = [&](double z) {
      std::array<std::array<double, 3>, 3> e{};
      e[0][0] = a[0] + b[0] * z;
      e[1][1] = a[1] + b[1] * z;
      e[0][1] = e[1][0] = a[2] + b[2] * z;
      return e;
    };

    // Bonds owned by one column: every forward direction from each layer. Cell rule in an
    // unbounded plate: in-plane bonds of the two outer layers lie in a free face (1/2).
    for (int layer = 0; layer < m; ++layer)
      for (int d = 0; d < CubicLattice::n_directions; ++d)
        {
          const auto &e = CubicLattice::directions()[d];
          const int other = layer + e[2];
          if (other < 0 || other >= m)
            continue;
          const bool in_plane = e[2] == 0;
          const bool diagonal = CubicLattice::is_diagonal(d);
          double factor = (in_plane && (layer == 0 || layer == m - 1)) ? 0.5 : 1.0;
          if (in_plane && !factors.empty())
            factor *= diagonal ? factors[layer].diagonal : factors[layer].edge;
          const double kn = factor * (diagonal ? k_.kn_diagonal : k_.kn_edge);
          const double ks = factor * (diagonal ? k_.ks_diagonal : k_.ks_edge);
          const double length = L * std::sqrt(double(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
          const double n[3] = {L * e[0] / length, L * e[1] / length, L * e[2] / length};
          // Imposed relative displacement: l eps(z_mid) n.
          const auto eps = strain(0.5 * (z_of(layer) + z_of(other)));
          double imposed[3];
          for (int i = 0; i < 3; ++i)
            imposed[i] = length * (eps[i][0] * n[0] + eps[i][1] * n[1] + eps[i][2] * n[2]);
          // Free part v_other - v_layer.
          auto functional = [&](int component) {
            Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * m);
            f[3 * other + component] += 1.0;
            f[3 * layer + component] -= 1.0;
            return f;
          };
          // Normal: 1/2 kn (n . du)^2.
          Eigen::VectorXd an = Eigen::VectorXd::Zero(3 * m);
          double bn = 0;
          for (int c = 0; c < 3; ++c)
            an += n[c] * functional(c), bn += n[c] * imposed[c];
          q.add(kn, an, bn);
          (void)ks; // tangential springs are cell terms in the objective model (below)
        }
    // Cells: one per layer gap and column. Their strain is eps(z_c) + sym(dv (x) e_z) / L with
    // dv = v_{k+1} - v_k. Volumetric: 1/2 K_v L^3 (tr eps)^2. Tangential (nu < 1/4): each bond's
    // tangential stiffness shared by the cells containing it, 1/2 sum_dir c_dir |P(eps n)|^2.
    for (int layer = 0; layer + 1 < m; ++layer)
      {
        const double z_c = z_of(layer + 0.5);
        // eps_ij as affine functionals of v: eps_ij = alpha_ij . v + beta_ij.
        Eigen::VectorXd alpha[3][3];
        double beta[3][3] = {};
        const auto eps_c = strain(z_c);
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            alpha[i][j] = Eigen::VectorXd::Zero(3 * m), beta[i][j] = eps_c[i][j];
        for (int i = 0; i < 3; ++i)
          {
            // d(v_i)/dz enters eps_iz and eps_zi with weight 1/2 (eps_zz with 1).
            Eigen::VectorXd dvi = Eigen::VectorXd::Zero(3 * m);
            dvi[3 * (layer + 1) + i] += 1.0 / L;
            dvi[3 * layer + i] -= 1.0 / L;
            alpha[i][2] += 0.5 * dvi;
            alpha[2][i] += 0.5 * dvi;
          }
        if (k_.volumetric_modulus != 0.0)
          q.add(k_.volumetric_modulus * L * L * L, alpha[0][0] + alpha[1][1] + alpha[2][2],
                beta[0][0] + beta[1][1] + beta[2][2]);
        if (k_.ks_edge == 0.0 && k_.ks_diagonal == 0.0)
          continue;
        for (int d = 0; d < CubicLattice::n_directions; ++d)
          {
            const auto &e = CubicLattice::directions()[d];
            const bool diagonal = CubicLattice::is_diagonal(d);
            const double ks = diagonal ? k_.ks_diagonal : k_.ks_edge;
            const double length2 = (diagonal ? 2.0 : 1.0) * L * L;
            // The cell's bonds in direction d and the layers they lie in.
            std::vector<int> bond_layers;
            if (e[2] == 0)
              {
                const int copies = diagonal ? 1 : 2; // per face of the cell
                for (int c = 0; c < copies; ++c)
                  bond_layers.push_back(layer), bond_layers.push_back(layer + 1);
              }
            else
              for (int c = 0; c < (diagonal ? 2 : 4); ++c)
                bond_layers.push_back(-1); // out of plane: spans the gap
            double coefficient = 0;
            for (int bl : bond_layers)
              {
                double factor = 1.0, n_cells = CubicLattice::n_cells_of_bond_unbounded(d);
                if (bl >= 0)
                  {
                    const bool surface = bl == 0 || bl == m - 1;
                    factor = surface ? 0.5 : 1.0;      // cell rule
                    n_cells = surface ? 0.5 * n_cells : n_cells; // cells on one side only
                    if (!factors.empty())
                      factor *= diagonal ? factors[bl].diagonal : factors[bl].edge;
                  }
                coefficient += factor * ks * length2 / n_cells;
              }
            const double len = std::sqrt(double(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
            const double n[3] = {e[0] / len, e[1] / len, e[2] / len};
            // (eps n)_i - (n . eps n) n_i, each affine in v.
            Eigen::VectorXd en_a[3], q_a = Eigen::VectorXd::Zero(3 * m);
            double en_b[3], q_b = 0;
            for (int i = 0; i < 3; ++i)
              {
                en_a[i] = Eigen::VectorXd::Zero(3 * m);
                en_b[i] = 0;
                for (int j = 0; j < 3; ++j)
                  en_a[i] += n[j] * alpha[i][j], en_b[i] += n[j] * beta[i][j];
                q_a += n[i] * en_a[i], q_b += n[i] * en_b[i];
              }
            for (int i = 0; i < 3; ++i)
              q.add(coefficient, en_a[i] - n[i] * q_a, en_b[i] - n[i] * q_b);
          }
      }
    return q.minimum() / (L * L);
  }

  double PlateCellProblem::membrane_stiffness(const Factors &factors) const
  {
    return membrane_moduli(factors)[0];
  }

  double PlateCellProblem::bending_stiffness(const Factors &factors) const
  {
    return bending_moduli(factors)[0];
  }

  namespace
  {
    // Moduli {11, 12, 66} from energies of unit modes: W(x) = 1/2 X11 (x1^2 + x2^2) + X12 x1 x2
    // + 2 X66 x6^2 for a symmetric in-plane tensor (x1, x2, x6 = xy tensor component).
    template <class Energy>
    std::array<double, 3> moduli(Energy energy)
    {
      const double e = 1e-3;
      const double w11 = energy({{e, 0, 0}}), w_both = energy({{e, e, 0}}), w66 = energy({{0, 0, e}});
      const double x11 = 2 * w11 / (e * e);
      const double x12 = (w_both - 2 * w11) / (e * e);
      const double x66 = w66 / (2 * e * e);
      return {{x11, x12, x66}};
    }
  } // namespace

  std::array<double, 3> PlateCellProblem::membrane_moduli(const Factors &factors) const
  {
    return moduli([&](const std::array<double, 3> &x) { return energy_per_area(x, {{0, 0, 0}}, factors); });
  }

  std::array<double, 3> PlateCellProblem::bending_moduli(const Factors &factors) const
  {
    return moduli([&](const std::array<double, 3> &x) { return energy_per_area({{0, 0, 0}}, x, factors); });
  }

  PlateCellProblem::Factors PlateCellProblem::calibrated_layer_factors() const
  {
    const int m = static_cast<int>(n_layers_);
    // x = (surface edge, surface diagonal, inner edge, inner diagonal).
    auto factors_of = [&](const Eigen::Vector4d &x) {
      Factors f(m, LayerFactor{x[2], x[3]});
      f.front() = f.back() = LayerFactor{x[0], x[1]};
      return f;
    };
    const double A0 = continuum_membrane_stiffness(), D0 = continuum_bending_stiffness();
    const double shear = 0.5 * (1 - nu_);
    auto equations = [&](const Eigen::Vector4d &x) {
      const Factors f = factors_of(m == 2 ? Eigen::Vector4d(x[0], x[1], x[0], x[1]) : x);
      const auto A = membrane_moduli(f), D = bending_moduli(f);
      return Eigen::Vector4d(A[0] / A0 - 1, A[2] / (shear * A0) - 1, D[0] / D0 - 1, D[2] / (shear * D0) - 1);
    };
    Eigen::Vector4d x(1, 1, 1, 1);
    const int n_unknowns = m == 2 ? 2 : 4; // two layers: only the bending equations
    for (int it = 0; it < 50; ++it)
      {
        const Eigen::Vector4d f = equations(x);
        Eigen::MatrixXd J(4, n_unknowns);
        const double h = 1e-6;
        for (int c = 0; c < n_unknowns; ++c)
          {
            Eigen::Vector4d xh = x;
            xh[c] += h;
            J.col(c) = (equations(xh) - f) / h;
          }
        Eigen::VectorXd step;
        if (m == 2)
          step = J.bottomRows(2).partialPivLu().solve(f.tail(2));
        else
          step = J.partialPivLu().solve(f);
        x.head(n_unknowns) -= step;
        if (step.cwiseAbs().maxCoeff() < 1e-13)
          break;
      }
    if (m == 2)
      x[2] = x[0], x[3] = x[1];
    if ((x.array() <= 0).any())
      throw std::runtime_error("through-thickness calibration gave a non-positive spring factor");
    return factors_of(x);
  }
} // namespace dsem
