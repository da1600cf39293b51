#include "dsem/bonds/ElasticRowKernel.h"

#include "dsem/bonds/CellTerms.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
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
          auto bond = [&](int i, double &gx, double &gy, double &gz) -> double {
            const double kn = kn_table[c[i]];
            const double dx = bx[i] - ax[i], dy = by[i] - ay[i], dz = bz[i] - az[i];
            if constexpr (classic)
              {
                const double ks = ks_table[c[i]];
                const double dn = n0 * dx + n1 * dy + n2 * dz;
                const double tx = dx - dn * n0, ty = dy - dn * n1, tz = dz - dn * n2;
                gx = kn * dn * n0 + ks * tx, gy = kn * dn * n1 + ks * ty, gz = kn * dn * n2 + ks * tz;
                return 0.5 * (kn * dn * dn + ks * (tx * tx + ty * ty + tz * tz));
              }
            else
              {
                const double qx = X0 + dx, qy = X1 + dy, qz = X2 + dz;
                const double length = std::sqrt(qx * qx + qy * qy + qz * qz);
                const double elongation =
                  (2 * (X0 * dx + X1 * dy + X2 * dz) + dx * dx + dy * dy + dz * dz) / (length + l0);
                const double scale = kn * elongation / length;
                gx = scale * qx, gy = scale * qy, gz = scale * qz;
                return 0.5 * kn * elongation * elongation;
              }
          };
          double *sx = fx + row, *sy = fy + row, *sz = fz + row;
          double *tx = fx + row + off, *ty = fy + row + off, *tz = fz + row + off;
          if (e[1] == 0 && e[2] == 0)
            {
              // Bonds along the row: i and i + 1 both get written, so through a buffer.
              double *g = buffers.get(3, nx);
              double *gx = g, *gy = g + nx, *gz = g + 2 * nx;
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
          double *g = buffers.get(24, nx);
          double energy = 0;
          if constexpr (!tangential)
            {
              // Volumetric cells written out so that the loop vectorises: G from the corner
              // sums, theta = det(I + G) - 1 without cancellation, P = K theta cof(I + G).
              double *f0 = g, *stride = g; // corner a, component c at g[(3 a + c) nx + i]
              (void)f0, (void)stride;
#pragma omp simd reduction(+ : energy)
              for (int i = 0; i < count; ++i)
                {
                  const double K = vol_table[cell_codes[row + i]];
                  const std::size_t q0 = yz[0] + i, q2 = yz[1] + i, q4 = yz[2] + i, q6 = yz[3] + i;
                  double G[3][3];
                  const double *comp[3] = {ux, uy, uz};
                  for (int c = 0; c < 3; ++c)
                    {
                      const double *v = comp[c];
                      const double u0 = v[q0], u1 = v[q0 + 1], u2 = v[q2], u3 = v[q2 + 1], u4 = v[q4], u5 = v[q4 + 1],
                                   u6 = v[q6], u7 = v[q6 + 1];
                      G[c][0] = (u1 + u3 + u5 + u7 - u0 - u2 - u4 - u6) * inv_4L;
                      G[c][1] = (u2 + u3 + u6 + u7 - u0 - u1 - u4 - u5) * inv_4L;
                      G[c][2] = (u4 + u5 + u6 + u7 - u0 - u1 - u2 - u3) * inv_4L;
                    }
                  const double trace = G[0][0] + G[1][1] + G[2][2];
                  const double trace_square = G[0][0] * G[0][0] + G[1][1] * G[1][1] + G[2][2] * G[2][2] +
                                              2 * (G[0][1] * G[1][0] + G[0][2] * G[2][0] + G[1][2] * G[2][1]);
                  const double det = G[0][0] * (G[1][1] * G[2][2] - G[1][2] * G[2][1]) -
                                     G[0][1] * (G[1][0] * G[2][2] - G[1][2] * G[2][0]) +
                                     G[0][2] * (G[1][0] * G[2][1] - G[1][1] * G[2][0]);
                  const double theta = trace + 0.5 * (trace * trace - trace_square) + det;
                  const double F00 = 1 + G[0][0], F11 = 1 + G[1][1], F22 = 1 + G[2][2];
                  const double F01 = G[0][1], F02 = G[0][2], F10 = G[1][0], F12 = G[1][2], F20 = G[2][0], F21 = G[2][1];
                  const double scale = K * theta * inv_4L;
                  // cof(F) scaled: c[i][J] = K theta cof(F)_iJ / (4 L).
                  const double c00 = scale * (F11 * F22 - F12 * F21), c01 = scale * (F12 * F20 - F10 * F22),
                               c02 = scale * (F10 * F21 - F11 * F20);
                  const double c10 = scale * (F02 * F21 - F01 * F22), c11 = scale * (F00 * F22 - F02 * F20),
                               c12 = scale * (F01 * F20 - F00 * F21);
                  const double c20 = scale * (F01 * F12 - F02 * F11), c21 = scale * (F02 * F10 - F00 * F12),
                               c22 = scale * (F00 * F11 - F01 * F10);
                  energy += 0.5 * K * theta * theta;
                  // f_a = -(s_a0 c_0 + s_a1 c_1 + s_a2 c_2) per component.
                  const double cc[3][3] = {{c00, c01, c02}, {c10, c11, c12}, {c20, c21, c22}};
                  for (int c = 0; c < 3; ++c)
                    {
                      const double a = cc[c][0], b = cc[c][1], e = cc[c][2];
                      g[(3 * 0 + c) * nx + i] = a + b + e;
                      g[(3 * 1 + c) * nx + i] = -a + b + e;
                      g[(3 * 2 + c) * nx + i] = a - b + e;
                      g[(3 * 3 + c) * nx + i] = -a - b + e;
                      g[(3 * 4 + c) * nx + i] = a + b - e;
                      g[(3 * 5 + c) * nx + i] = -a + b - e;
                      g[(3 * 6 + c) * nx + i] = a - b - e;
                      g[(3 * 7 + c) * nx + i] = -a - b - e;
                    }
                }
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
