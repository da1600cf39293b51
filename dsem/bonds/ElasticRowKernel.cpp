#include "dsem/bonds/ElasticRowKernel.h"

#include "dsem/bonds/CellTerms.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

namespace dsem
{
  namespace
  {
    constexpr int nd = CubicLattice::n_directions;

    // Calls body(j, k) for every row, on all threads, in two colours of slabs along the larger of
    // the y and z extents: a slab's writes reach at most one row or plane into its neighbours,
    // which belong to the other colour. Returns the sum of what body returns.
    template <class Body>
    double for_each_row(int ny, int nz, Body &&body)
    {
      const bool along_z = nz >= ny;
      const int extent = along_z ? nz : ny, other = along_z ? ny : nz;
      const int threads = omp_get_max_threads();
      const int n_slabs = std::min(2 * threads, extent / 2);
      double sum = 0;
      if (threads == 1 || n_slabs < 2)
        {
          for (int k = 0; k < nz; ++k)
            for (int j = 0; j < ny; ++j)
              sum += body(j, k);
          return sum;
        }
#pragma omp parallel reduction(+ : sum)
      for (int colour = 0; colour < 2; ++colour)
        {
#pragma omp for schedule(static)
          for (int slab = colour; slab < n_slabs; slab += 2)
            {
              const int begin = static_cast<int>(static_cast<long>(extent) * slab / n_slabs);
              const int end = static_cast<int>(static_cast<long>(extent) * (slab + 1) / n_slabs);
              for (int a = begin; a < end; ++a)
                for (int b = 0; b < other; ++b)
                  sum += along_z ? body(b, a) : body(a, b);
            }
          // The implicit barrier of omp for separates the colours.
        }
      return sum;
    }

    // Expands a row's one-byte stiffness codes into values, because a lookup through a code does
    // not vectorise. Most rows hold one code except at their two ends (x faces): `interior` is
    // that code (LatticeStiffness::row_interior_bond_codes), or 0.
    void expand_codes(const std::uint8_t *c, int count, std::uint8_t interior, const double *table, double *out)
    {
      if (interior != 0)
        {
          std::fill(out + 1, out + count - 1, table[interior]);
          out[0] = table[c[0]], out[count - 1] = table[c[count - 1]];
        }
      else
        for (int i = 0; i < count; ++i)
          out[i] = table[c[i]];
    }

    struct RowBuffers
    {
      std::vector<double> values;
      double *get(std::size_t n_arrays, std::size_t length)
      {
        if (values.size() < n_arrays * length)
          values.assign(n_arrays * length, 0.0);
        return values.data();
      }
    };
  } // namespace

  template <bool classic, bool volumetric, bool tangential>
  double ElasticRowKernel::compute(const LatticeStiffness &k, const VectorField &u, VectorField &f)
  {
    const CubicLattice &lattice = k.lattice();
    const int nx = lattice.n()[0], ny = lattice.n()[1], nz = lattice.n()[2];
    const std::size_t N = lattice.n_spheres();
    const double L = lattice.spacing();
    const std::uint8_t *codes = k.bond_codes().data();
    const std::uint8_t *row_codes = k.row_interior_bond_codes().data();
    const std::size_t n_rows = static_cast<std::size_t>(ny) * nz;
    const double *kn_table = k.normal_table().data();
    const double *ks_table = k.tangential_table().data();
    const double *ux = u.x.data(), *uy = u.y.data(), *uz = u.z.data();
    double *fx = f.x.data(), *fy = f.y.data(), *fz = f.z.data();

#pragma omp parallel for schedule(static)
    for (std::size_t s = 0; s < N; ++s)
      fx[s] = fy[s] = fz[s] = 0.0;

    static thread_local RowBuffers buffers;
    double W = for_each_row(ny, nz, [&](int j, int kz) -> double {
      const std::size_t row = static_cast<std::size_t>(nx) * (j + static_cast<std::size_t>(ny) * kz);
      double energy = 0;
      double *const scratch = buffers.get(5, nx);
      for (int d = 0; d < nd; ++d)
        {
          const auto &e = CubicLattice::directions()[d];
          if (j + e[1] < 0 || j + e[1] >= ny || kz + e[2] < 0 || kz + e[2] >= nz)
            continue;
          const int count = nx - e[0];
          const std::ptrdiff_t off = lattice.offset(d);
          const double X0 = L * e[0], X1 = L * e[1], X2 = L * e[2];
          const double l0 = std::sqrt(X0 * X0 + X1 * X1 + X2 * X2);
          const double n0 = X0 / l0, n1 = X1 / l0, n2 = X2 / l0;
          const std::uint8_t *c = codes + d * N + row;
          const double *ax = ux + row, *ay = uy + row, *az = uz + row;
          const double *bx = ux + row + off, *by = uy + row + off, *bz = uz + row + off;
          double *const kn = scratch, *const ks = scratch + nx;
          const std::uint8_t interior = row_codes[d * n_rows + row / nx];
          expand_codes(c, count, interior, kn_table, kn);
          if constexpr (classic)
            expand_codes(c, count, interior, ks_table, ks);
          // Force on the first sphere of bond i (towards the second when stretched), energy.
          auto bond = [&](int i, double &gx, double &gy, double &gz) -> double {
            const double dx = bx[i] - ax[i], dy = by[i] - ay[i], dz = bz[i] - az[i];
            if constexpr (classic)
              {
                const double dn = n0 * dx + n1 * dy + n2 * dz;
                const double tx = dx - dn * n0, ty = dy - dn * n1, tz = dz - dn * n2;
                gx = kn[i] * dn * n0 + ks[i] * tx, gy = kn[i] * dn * n1 + ks[i] * ty, gz = kn[i] * dn * n2 + ks[i] * tz;
                return 0.5 * (kn[i] * dn * dn + ks[i] * (tx * tx + ty * ty + tz * tz));
              }
            else
              {
                // elongation = (|X + du|^2 - l0^2) / (l + l0) without cancellation; one division
                // serves both the elongation and the force scale kn elongation / l.
                const double qx = X0 + dx, qy = X1 + dy, qz = X2 + dz;
                const double length = std::sqrt(qx * qx + qy * qy + qz * qz);
                const double numerator = 2 * (X0 * dx + X1 * dy + X2 * dz) + dx * dx + dy * dy + dz * dz;
                const double r = 1.0 / (length * (length + l0));
                const double scale = kn[i] * numerator * r;
                const double elongation = numerator * length * r;
                gx = scale * qx, gy = scale * qy, gz = scale * qz;
                return 0.5 * kn[i] * elongation * elongation;
              }
          };
          double *sx = fx + row, *sy = fy + row, *sz = fz + row;
          double *tx = fx + row + off, *ty = fy + row + off, *tz = fz + row + off;
          if (e[1] == 0 && e[2] == 0)
            {
              // Bonds along the row: i and i + 1 both get written, so through a buffer.
              double *gx = scratch + 2 * nx, *gy = gx + nx, *gz = gy + nx;
#pragma omp simd reduction(+ : energy)
              for (int i = 0; i < count; ++i)
                energy += bond(i, gx[i], gy[i], gz[i]);
#pragma omp simd
              for (int i = 0; i < count; ++i)
                sx[i] += gx[i], sy[i] += gy[i], sz[i] += gz[i];
#pragma omp simd
              for (int i = 0; i < count; ++i)
                tx[i] -= gx[i], ty[i] -= gy[i], tz[i] -= gz[i];
            }
          else
            {
#pragma omp simd reduction(+ : energy)
              for (int i = 0; i < count; ++i)
                {
                  double gx, gy, gz;
                  energy += bond(i, gx, gy, gz);
                  sx[i] += gx, sy[i] += gy, sz[i] += gz;
                  tx[i] -= gx, ty[i] -= gy, tz[i] -= gz;
                }
            }
        }
      return energy;
    });

    if constexpr (volumetric || tangential)
      {
        const std::uint8_t *cell_codes = k.cell_codes().data();
        const double *vol_table = k.volumetric_table().data();
        const double inv_4L = 0.25 / L;
        const std::size_t plane = static_cast<std::size_t>(nx) * ny;
        W += for_each_row(ny - 1, nz - 1, [&](int j, int kz) -> double {
          const std::size_t row = static_cast<std::size_t>(nx) * (j + static_cast<std::size_t>(ny) * kz);
          const int count = nx - 1;
          // Corner (a): offset (a & 1) along x, then y (a >> 1 & 1) and z (a >> 2 & 1).
          const std::size_t yz[4] = {row, row + nx, row + plane, row + plane + nx};
          // Per cell, the forces on its x-lower and x-upper corners of each (y, z) pair.
          double *g = buffers.get(25, nx);
          double energy = 0;
          if constexpr (!tangential)
            {
              // Volumetric cells written out so that the loop vectorises: G from the corner
              // sums, theta = det(I + G) - 1 without cancellation, P = K theta cof(I + G).
              // Buffer layout: corner a, component c at g[(3 a + c) nx + i].
              double *const modulus = g + 24 * nx;
              expand_codes(cell_codes + row, count, k.row_interior_cell_codes()[row / nx], vol_table, modulus);
              // Rows of the 8 corners (lower in x; the upper corner of cell i is i + 1) and
              // their forces, as plain pointers so that the loop keeps them in registers.
              const double *x0 = ux + yz[0], *x2 = ux + yz[1], *x4 = ux + yz[2], *x6 = ux + yz[3];
              const double *y0 = uy + yz[0], *y2 = uy + yz[1], *y4 = uy + yz[2], *y6 = uy + yz[3];
              const double *z0 = uz + yz[0], *z2 = uz + yz[1], *z4 = uz + yz[2], *z6 = uz + yz[3];
              double *fx0 = fx + yz[0], *fx2 = fx + yz[1], *fx4 = fx + yz[2], *fx6 = fx + yz[3];
              double *fy0 = fy + yz[0], *fy2 = fy + yz[1], *fy4 = fy + yz[2], *fy6 = fy + yz[3];
              double *fz0 = fz + yz[0], *fz2 = fz + yz[1], *fz4 = fz + yz[2], *fz6 = fz + yz[3];
              double *const gx1 = g + 3 * nx, *const gx3 = g + 9 * nx, *const gx5 = g + 15 * nx, *const gx7 = g + 21 * nx;
              double *const gy1 = gx1 + nx, *const gy3 = gx3 + nx, *const gy5 = gx5 + nx, *const gy7 = gx7 + nx;
              double *const gz1 = gy1 + nx, *const gz3 = gy3 + nx, *const gz5 = gy5 + nx, *const gz7 = gy7 + nx;
#pragma omp simd reduction(+ : energy)
              for (int i = 0; i < count; ++i)
                {
                    // G[c][J] = sum over corners of u_c s_J / (4 L).
                    // (i is passed, not captured: a captured loop index keeps the loop scalar.)
                    auto gradient = [inv_4L](int i, const double *r0, const double *r2, const double *r4,
                                             const double *r6, double &g0, double &g1, double &g2) {
                      const double u0 = r0[i], u1 = r0[i + 1], u2 = r2[i], u3 = r2[i + 1], u4 = r4[i], u5 = r4[i + 1],
                                   u6 = r6[i], u7 = r6[i + 1];
                      g0 = (u1 + u3 + u5 + u7 - u0 - u2 - u4 - u6) * inv_4L;
                      g1 = (u2 + u3 + u6 + u7 - u0 - u1 - u4 - u5) * inv_4L;
                      g2 = (u4 + u5 + u6 + u7 - u0 - u1 - u2 - u3) * inv_4L;
                    };
                    double G00, G01, G02, G10, G11, G12, G20, G21, G22;
                    gradient(i, x0, x2, x4, x6, G00, G01, G02);
                    gradient(i, y0, y2, y4, y6, G10, G11, G12);
                    gradient(i, z0, z2, z4, z6, G20, G21, G22);
                    const double trace = G00 + G11 + G22;
                    const double trace_square =
                      G00 * G00 + G11 * G11 + G22 * G22 + 2 * (G01 * G10 + G02 * G20 + G12 * G21);
                    const double det = G00 * (G11 * G22 - G12 * G21) - G01 * (G10 * G22 - G12 * G20) +
                                       G02 * (G10 * G21 - G11 * G20);
                    const double theta = trace + 0.5 * (trace * trace - trace_square) + det;
                    const double F00 = 1 + G00, F11 = 1 + G11, F22 = 1 + G22;
                    const double scale = modulus[i] * theta * inv_4L;
                    // c_iJ = K theta cof(F)_iJ / (4 L); the force on corner a is -(c_i . s_a).
                    const double c00 = scale * (F11 * F22 - G12 * G21), c01 = scale * (G12 * G20 - G10 * F22),
                                 c02 = scale * (G10 * G21 - F11 * G20);
                    const double c10 = scale * (G02 * G21 - G01 * F22), c11 = scale * (F00 * F22 - G02 * G20),
                                 c12 = scale * (G01 * G20 - F00 * G21);
                    const double c20 = scale * (G01 * G12 - G02 * F11), c21 = scale * (G02 * G10 - F00 * G12),
                                 c22 = scale * (F00 * F11 - G01 * G10);
                    energy += 0.5 * modulus[i] * theta * theta;
                    // x-lower corners (a even) are written directly (no other cell of this row
                    // writes sphere i there); x-upper corners go through the buffer.
                    auto corners = [](int i, double a, double b, double e, double *f0, double *f2, double *f4,
                                      double *f6, double *g1, double *g3, double *g5, double *g7) {
                      f0[i] += a + b + e;
                      f2[i] += a - b + e;
                      f4[i] += a + b - e;
                      f6[i] += a - b - e;
                      g1[i] = -a + b + e;
                      g3[i] = -a - b + e;
                      g5[i] = -a + b - e;
                      g7[i] = -a - b - e;
                    };
                    corners(i, c00, c01, c02, fx0, fx2, fx4, fx6, gx1, gx3, gx5, gx7);
                    corners(i, c10, c11, c12, fy0, fy2, fy4, fy6, gy1, gy3, gy5, gy7);
                    corners(i, c20, c21, c22, fz0, fz2, fz4, fz6, gz1, gz3, gz5, gz7);
                  }
              for (int pair = 0; pair < 4; ++pair)
                {
                  const double *upper = g + (3 * (2 * pair + 1)) * nx;
                  double *rx = fx + yz[pair], *ry = fy + yz[pair], *rz = fz + yz[pair];
#pragma omp simd
                  for (int i = 0; i < count; ++i)
                    rx[i + 1] += upper[i], ry[i + 1] += upper[nx + i], rz[i + 1] += upper[2 * nx + i];
                }
              return energy;
            }
          else
            for (int i = 0; i < count; ++i)
              {
                const double K = vol_table[cell_codes[row + i]];
                double uc[8][3];
                for (int a = 0; a < 8; ++a)
                  {
                    const std::size_t q = yz[a >> 1] + i + (a & 1);
                    uc[a][0] = ux[q], uc[a][1] = uy[q], uc[a][2] = uz[q];
                  }
                const CellTerms::Matrix G = CellTerms::displacement_gradient(uc, inv_4L);
                CellTerms::Matrix P{};
                if constexpr (volumetric)
                  energy += CellTerms::add_volumetric(G, K, P);
                energy += CellTerms::add_tangential(G, k.cell_tangential(row + i), P);
                for (int a = 0; a < 8; ++a)
                  {
                    const double s0 = (a & 1) ? inv_4L : -inv_4L, s1 = ((a >> 1) & 1) ? inv_4L : -inv_4L,
                                 s2 = ((a >> 2) & 1) ? inv_4L : -inv_4L;
                    double *slot = g + (3 * a) * nx;
                    slot[i] = -(P[0][0] * s0 + P[0][1] * s1 + P[0][2] * s2);
                    slot[nx + i] = -(P[1][0] * s0 + P[1][1] * s1 + P[1][2] * s2);
                    slot[2 * nx + i] = -(P[2][0] * s0 + P[2][1] * s1 + P[2][2] * s2);
                  }
              }
          for (int pair = 0; pair < 4; ++pair)
            {
              const double *lower = g + (3 * (2 * pair)) * nx, *upper = g + (3 * (2 * pair + 1)) * nx;
              double *rx = fx + yz[pair], *ry = fy + yz[pair], *rz = fz + yz[pair];
#pragma omp simd
              for (int i = 0; i < count; ++i)
                rx[i] += lower[i], ry[i] += lower[nx + i], rz[i] += lower[2 * nx + i];
#pragma omp simd
              for (int i = 0; i < count; ++i)
                rx[i + 1] += upper[i], ry[i + 1] += upper[nx + i], rz[i + 1] += upper[2 * nx + i];
            }
          return energy;
        });
      }
    return W;
  }

  template double ElasticRowKernel::compute<true, false, false>(const LatticeStiffness &, const VectorField &, VectorField &);
  template double ElasticRowKernel::compute<false, false, false>(const LatticeStiffness &, const VectorField &, VectorField &);
  template double ElasticRowKernel::compute<false, true, false>(const LatticeStiffness &, const VectorField &, VectorField &);
  template double ElasticRowKernel::compute<false, false, true>(const LatticeStiffness &, const VectorField &, VectorField &);
  template double ElasticRowKernel::compute<false, true, true>(const LatticeStiffness &, const VectorField &, VectorField &);
} // namespace dsem
