// Energy, first Piola stress and tangent of the per-cell terms of the objective model, as
// functions of the cell's displacement gradient at its centre,
//   G = sum_a u_a (x) s_a / (4 L),  F = I + G,  s_a in {-1, 1}^3 the corner's sign vector,
// so that the force on corner a is f_a = -P s_a / (4 L) with P = dW/dF. Both terms depend on F
// only through rotation-invariant measures (det F; E = (F^T F - I) / 2), so any rigid motion
// costs nothing. Both measures are formed from G, not F, so that small strains keep full
// relative precision (det F - 1 from F loses 8 digits at a strain of 1e-8).
#pragma once

#include "dsem/lattice/CubicLattice.h"

#include <array>
#include <cmath>

namespace dsem
{
  struct CellTerms
  {
    using Matrix = std::array<std::array<double, 3>, 3>;
    using Tangential = std::array<double, CubicLattice::n_directions>;

    // Sign of component d of corner a (corner a has grid offsets (a&1, a>>1&1, a>>2&1)).
    static double sign(int a, int d) { return ((a >> d) & 1) ? 1.0 : -1.0; }

    static const std::array<std::array<double, 3>, CubicLattice::n_directions> &unit_directions()
    {
      static const auto n = [] {
        std::array<std::array<double, 3>, CubicLattice::n_directions> u{};
        for (int d = 0; d < CubicLattice::n_directions; ++d)
          {
            const auto &e = CubicLattice::directions()[d];
            const double len = std::sqrt(double(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
            u[d] = {{e[0] / len, e[1] / len, e[2] / len}};
          }
        return u;
      }();
      return n;
    }

    // G from the 8 corner displacements.
    static Matrix displacement_gradient(const double u[8][3], double inv_4L)
    {
      Matrix G{};
      for (int a = 0; a < 8; ++a)
        for (int i = 0; i < 3; ++i)
          for (int J = 0; J < 3; ++J)
            G[i][J] += u[a][i] * sign(a, J) * inv_4L;
      return G;
    }

    static Matrix deformation_gradient(const Matrix &G)
    {
      Matrix F = G;
      for (int i = 0; i < 3; ++i)
        F[i][i] += 1.0;
      return F;
    }

    // det(I + G) - 1 = tr G + (tr(G)^2 - tr(G^2)) / 2 + det G, without cancellation.
    static double dilatation(const Matrix &G)
    {
      const double trace = G[0][0] + G[1][1] + G[2][2];
      double trace_square = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          trace_square += G[i][j] * G[j][i];
      const double det = G[0][0] * (G[1][1] * G[2][2] - G[1][2] * G[2][1]) -
                         G[0][1] * (G[1][0] * G[2][2] - G[1][2] * G[2][0]) +
                         G[0][2] * (G[1][0] * G[2][1] - G[1][1] * G[2][0]);
      return trace + 0.5 * (trace * trace - trace_square) + det;
    }

    static Matrix cofactor(const Matrix &F)
    {
      Matrix C;
      C[0][0] = F[1][1] * F[2][2] - F[1][2] * F[2][1];
      C[0][1] = F[1][2] * F[2][0] - F[1][0] * F[2][2];
      C[0][2] = F[1][0] * F[2][1] - F[1][1] * F[2][0];
      C[1][0] = F[0][2] * F[2][1] - F[0][1] * F[2][2];
      C[1][1] = F[0][0] * F[2][2] - F[0][2] * F[2][0];
      C[1][2] = F[0][1] * F[2][0] - F[0][0] * F[2][1];
      C[2][0] = F[0][1] * F[1][2] - F[0][2] * F[1][1];
      C[2][1] = F[0][2] * F[1][0] - F[0][0] * F[1][2];
      C[2][2] = F[0][0] * F[1][1] - F[0][1] * F[1][0];
      return C;
    }

    // Volumetric term W = K theta^2 / 2, theta = det F - 1 (K = K_v L^3 times the cell weight).
    // Adds dW/dF to P; returns W.
    static double add_volumetric(const Matrix &G, double K, Matrix &P)
    {
      const Matrix C = cofactor(deformation_gradient(G));
      const double theta = dilatation(G);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          P[i][j] += K * theta * C[i][j];
      return 0.5 * K * theta * theta;
    }

    // Second Piola-Kirchhoff-like S = dW/dE of the tangential term for Green-Lagrange E.
    static double tangential_stress(const Matrix &E, const Tangential &c, Matrix &S)
    {
      double W = 0;
      for (int d = 0; d < CubicLattice::n_directions; ++d)
        {
          if (c[d] == 0.0)
            continue;
          const auto &n = unit_directions()[d];
          double En[3];
          for (int i = 0; i < 3; ++i)
            En[i] = E[i][0] * n[0] + E[i][1] * n[1] + E[i][2] * n[2];
          const double q = n[0] * En[0] + n[1] * En[1] + n[2] * En[2];
          W += 0.5 * c[d] * (En[0] * En[0] + En[1] * En[1] + En[2] * En[2] - q * q);
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
              S[i][j] += c[d] * (0.5 * (En[i] * n[j] + n[i] * En[j]) - q * n[i] * n[j]);
        }
      return W;
    }

    // E = (G + G^T + G^T G) / 2.
    static Matrix green_lagrange(const Matrix &G)
    {
      Matrix E;
      for (int I = 0; I < 3; ++I)
        for (int J = 0; J < 3; ++J)
          E[I][J] = 0.5 * (G[I][J] + G[J][I] + G[0][I] * G[0][J] + G[1][I] * G[1][J] + G[2][I] * G[2][J]);
      return E;
    }

    // Tangential term: adds P = F S to P; returns W. plastic (6 components xx yy zz yz xz xy, may
    // be null): the plastic strain the term does not see (j2 plasticity); stress_out (may be
    // null): S in the same 6 components, which is -dW/d(plastic).
    static double add_tangential(const Matrix &G, const Tangential &c, Matrix &P, const double *plastic = nullptr,
                                 double *stress_out = nullptr)
    {
      const Matrix F = deformation_gradient(G);
      Matrix E = green_lagrange(G);
      if (plastic)
        {
          const int index[3][3] = {{0, 5, 4}, {5, 1, 3}, {4, 3, 2}};
          for (int I = 0; I < 3; ++I)
            for (int J = 0; J < 3; ++J)
              E[I][J] -= plastic[index[I][J]];
        }
      Matrix S{};
      const double W = tangential_stress(E, c, S);
      if (stress_out)
        {
          stress_out[0] = S[0][0], stress_out[1] = S[1][1], stress_out[2] = S[2][2];
          stress_out[3] = S[1][2], stress_out[4] = S[0][2], stress_out[5] = S[0][1];
        }
      for (int i = 0; i < 3; ++i)
        for (int J = 0; J < 3; ++J)
          P[i][J] += F[i][0] * S[0][J] + F[i][1] * S[1][J] + F[i][2] * S[2][J];
      return W;
    }
  };
} // namespace dsem
