#include "dsem/bonds/TangentStiffness.h"

#include "dsem/bonds/CellTerms.h"

#include <array>
#include <cmath>
#include <vector>

namespace dsem
{
  namespace
  {
    constexpr int nd = CubicLattice::n_directions;
    using Triplet = Eigen::Triplet<double>;

    void add_bond_block(std::vector<Triplet> &t, std::size_t i, std::size_t j, const double K[3][3])
    {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          {
            if (K[a][b] == 0.0)
              continue;
            t.emplace_back(3 * i + a, 3 * i + b, K[a][b]);
            t.emplace_back(3 * j + a, 3 * j + b, K[a][b]);
            t.emplace_back(3 * i + a, 3 * j + b, -K[a][b]);
            t.emplace_back(3 * j + a, 3 * i + b, -K[a][b]);
          }
    }

    int levi_civita(int i, int j, int k)
    {
      return (i - j) * (j - k) * (k - i) / 2;
    }
  } // namespace

  void TangentStiffness::bond_block(const LatticeStiffness &k, std::size_t s, int d, const double du[3], double K[3][3],
                                    double plastic, bool yielding)
  {
    const double L = k.lattice().spacing();
    const auto &e = CubicLattice::directions()[d];
    const double X[3] = {L * e[0], L * e[1], L * e[2]};
    const double kn = k.normal(s, d);
    const double length0 = std::sqrt(X[0] * X[0] + X[1] * X[1] + X[2] * X[2]);
    if (k.model() == StiffnessModel::classic)
      {
        const double ks = k.tangential(s, d);
        const double kn_t = yielding ? 0.0 : kn;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            {
              const double nn = X[a] * X[b] / (length0 * length0);
              K[a][b] = kn_t * nn + ks * ((a == b) - nn);
            }
        return;
      }
    // Central spring: kn [n n + (l - l0) / l (I - n n)] at the current direction n.
    const double x[3] = {X[0] + du[0], X[1] + du[1], X[2] + du[2]};
    const double length = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    const double elongation =
      (2 * (X[0] * du[0] + X[1] * du[1] + X[2] * du[2]) + du[0] * du[0] + du[1] * du[1] + du[2] * du[2]) /
      (length + length0);
    const double geometric = (elongation - plastic) / length;
    const double material = yielding ? 0.0 : 1.0;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        {
          const double nn = x[a] * x[b] / (length * length);
          K[a][b] = kn * (material * nn + geometric * ((a == b) - nn));
        }
  }

  void TangentStiffness::cell_matrix(const LatticeStiffness &k, std::size_t c, const double uc[8][3], double Kc[24][24])
  {
    const double inv_4L = 0.25 / k.lattice().spacing();
    for (int A = 0; A < 24; ++A)
      for (int B = 0; B < 24; ++B)
        Kc[A][B] = 0.0;
    const CellTerms::Matrix Gu = CellTerms::displacement_gradient(uc, inv_4L);
    const CellTerms::Matrix F = CellTerms::deformation_gradient(Gu);
    double g[8][3];
    for (int a = 0; a < 8; ++a)
      for (int I = 0; I < 3; ++I)
        g[a][I] = CellTerms::sign(a, I) * inv_4L;

    const double Kv = k.volumetric(c);
    if (Kv != 0.0)
      {
        const CellTerms::Matrix C = CellTerms::cofactor(F);
        const double theta = CellTerms::dilatation(Gu);
        double Cg[8][3];
        for (int a = 0; a < 8; ++a)
          for (int i = 0; i < 3; ++i)
            Cg[a][i] = C[i][0] * g[a][0] + C[i][1] * g[a][1] + C[i][2] * g[a][2];
        for (int a = 0; a < 8; ++a)
          for (int b = 0; b < 8; ++b)
            {
              // d^2 J / dF_iI dF_jJ = eps_ijk eps_IJK F_kK, contracted with g_aI g_bJ:
              // eps_ijk w_k with w = F (g_a x g_b).
              const double cross[3] = {g[a][1] * g[b][2] - g[a][2] * g[b][1], g[a][2] * g[b][0] - g[a][0] * g[b][2],
                                       g[a][0] * g[b][1] - g[a][1] * g[b][0]};
              double w[3];
              for (int kk = 0; kk < 3; ++kk)
                w[kk] = F[kk][0] * cross[0] + F[kk][1] * cross[1] + F[kk][2] * cross[2];
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                  {
                    double second = 0;
                    for (int kk = 0; kk < 3; ++kk)
                      second += levi_civita(i, j, kk) * w[kk];
                    Kc[3 * a + i][3 * b + j] += Kv * (Cg[a][i] * Cg[b][j] + theta * second);
                  }
            }
      }

    const auto &coefficients = k.cell_tangential(c);
    bool tangential = false;
    for (double v : coefficients)
      tangential |= v != 0.0;
    if (tangential)
      {
        const CellTerms::Matrix E = CellTerms::green_lagrange(Gu);
        CellTerms::Matrix S{};
        CellTerms::tangential_stress(E, coefficients, S);
        for (int b = 0; b < 8; ++b)
          for (int j = 0; j < 3; ++j)
            {
              // dE / du_bj = sym(F_j. (x) g_b); S is linear in E, so dS = S(dE).
              CellTerms::Matrix dE;
              for (int K = 0; K < 3; ++K)
                for (int Lx = 0; Lx < 3; ++Lx)
                  dE[K][Lx] = 0.5 * (F[j][K] * g[b][Lx] + g[b][K] * F[j][Lx]);
              CellTerms::Matrix dS{};
              CellTerms::tangential_stress(dE, coefficients, dS);
              for (int a = 0; a < 8; ++a)
                for (int i = 0; i < 3; ++i)
                  {
                    double v = 0;
                    for (int I = 0; I < 3; ++I)
                      for (int J = 0; J < 3; ++J)
                        v += F[i][I] * dS[I][J] * g[a][J];
                    if (i == j)
                      for (int I = 0; I < 3; ++I)
                        for (int J = 0; J < 3; ++J)
                          v += g[a][I] * S[I][J] * g[b][J];
                    Kc[3 * a + i][3 * b + j] += v;
                  }
            }
      }
  }

  Eigen::SparseMatrix<double> TangentStiffness::assemble(const LatticeStiffness &k, const VectorField &u,
                                                         const SpringState *springs)
  {
    const CubicLattice &lattice = k.lattice();
    const std::size_t n = lattice.n_spheres();
    const bool cells = k.model() == StiffnessModel::objective && (k.has_cell_volumetric() || k.has_cell_tangential());
    std::vector<Triplet> t;
    t.reserve(36 * nd * n + (cells ? 24 * 24 * n : 0));
    for (std::size_t s = 0; s < n; ++s)
      for (int d = 0; d < nd; ++d)
        {
          if (!lattice.has_bond(s, d))
            continue;
          const std::size_t j = s + lattice.offset(d);
          const double du[3] = {u.x[j] - u.x[s], u.y[j] - u.y[s], u.z[j] - u.z[s]};
          double K[3][3];
          const std::size_t b = nd * s + d;
          const bool plastic = springs && springs->plastic_elongation;
          bond_block(k, s, d, du, K, plastic ? (*springs->plastic_elongation)[b] : 0.0,
                     plastic && springs->yielding && (*springs->yielding)[b]);
          add_bond_block(t, s, j, K);
        }
    if (cells)
      for (std::size_t c = 0; c < n; ++c)
        {
          if (!k.cell_codes()[c])
            continue;
          const auto corners = lattice.cell_spheres(c);
          double uc[8][3];
          for (int a = 0; a < 8; ++a)
            uc[a][0] = u.x[corners[a]], uc[a][1] = u.y[corners[a]], uc[a][2] = u.z[corners[a]];
          double Kc[24][24];
          cell_matrix(k, c, uc, Kc);
          for (int A = 0; A < 24; ++A)
            for (int B = 0; B < 24; ++B)
              if (Kc[A][B] != 0.0)
                t.emplace_back(3 * corners[A / 3] + A % 3, 3 * corners[B / 3] + B % 3, Kc[A][B]);
        }
    Eigen::SparseMatrix<double> K(3 * n, 3 * n);
    K.setFromTriplets(t.begin(), t.end());
    return K;
  }

  std::vector<double> TangentStiffness::absolute_row_sums(const LatticeStiffness &k)
  {
    const CubicLattice &lat = k.lattice();
    const std::size_t n = lat.n_spheres();
    std::vector<double> row(3 * n, 0.0);
    const double zero[3] = {0, 0, 0};
    for (std::size_t s = 0; s < n; ++s)
      for (int d = 0; d < CubicLattice::n_directions; ++d)
        if (lat.has_bond(s, d))
          {
            double K[3][3];
            TangentStiffness::bond_block(k, s, d, zero, K);
            const std::size_t j = s + lat.offset(d);
            for (int a = 0; a < 3; ++a)
              {
                const double sum = 2 * (std::abs(K[a][0]) + std::abs(K[a][1]) + std::abs(K[a][2]));
                row[3 * s + a] += sum;
                row[3 * j + a] += sum;
              }
          }
    if (k.model() == StiffnessModel::objective)
      {
        std::vector<std::array<double, 24>> code_rows(k.volumetric_table().size());
        std::vector<bool> known(code_rows.size(), false);
        const double uc[8][3] = {};
        for (std::size_t c = 0; c < n; ++c)
          {
            const std::uint8_t code = k.cell_codes()[c];
            if (!code)
              continue;
            if (!known[code])
              {
                double Kc[24][24];
                TangentStiffness::cell_matrix(k, c, uc, Kc);
                for (int A = 0; A < 24; ++A)
                  {
                    double sum = 0;
                    for (int B = 0; B < 24; ++B)
                      sum += std::abs(Kc[A][B]);
                    code_rows[code][A] = sum;
                  }
                known[code] = true;
              }
            const auto corners = lat.cell_spheres(c);
            for (int A = 0; A < 24; ++A)
              row[3 * corners[A / 3] + A % 3] += code_rows[code][A];
          }
      }
    return row;
  }
} // namespace dsem
