#include "dsem/bonds/ElasticRowKernel.h"

#include "dsem/bonds/CellTerms.h"
#include "dsem/bonds/RowBondLaw.h"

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
    // the y and z extents: a slab's writes reach at most one plane into its neighbours, which
    // belong to the other colour. Returns the sum of what body returns. zero_row(j, k) is called for
    // every row once, just before the first body that writes it (a plane a - 1, a or a + 1 along
    // the slab axis is written by the rows of plane a), so that the zeroing of the forces is not a
    // pass of its own: colour 0 zeroes its planes and the neighbour planes it writes into, colour 1
    // what remains of its own (slabs have at least 2 planes).
    template <class ZeroRow, class Body>
    double for_each_row(int ny, int nz, ZeroRow &&zero_row, Body &&body)
    {
      const bool along_z = nz >= ny;
      const int extent = along_z ? nz : ny, other = along_z ? ny : nz;
      const int threads = omp_get_max_threads();
      const int n_slabs = std::min(2 * threads, extent / 2);
      auto slab = [&](int begin, int end, int zero_begin, int zero_end) {
        double sum = 0;
        int next = zero_begin;
        for (int a = begin; a < end; ++a)
          {
            for (; next < zero_end && next <= a + 1; ++next)
              for (int b = 0; b < other; ++b)
                along_z ? zero_row(b, next) : zero_row(next, b);
            for (int b = 0; b < other; ++b)
              sum += along_z ? body(b, a) : body(a, b);
          }
        return sum;
      };
      if (threads == 1 || n_slabs < 2)
        return slab(0, extent, 0, extent);
      double sum = 0;
#pragma omp parallel reduction(+ : sum)
      for (int colour = 0; colour < 2; ++colour)
        {
#pragma omp for schedule(static)
          for (int s = colour; s < n_slabs; s += 2)
            {
              const int begin = static_cast<int>(static_cast<long>(extent) * s / n_slabs);
              const int end = static_cast<int>(static_cast<long>(extent) * (s + 1) / n_slabs);
              if (colour == 0)
                sum += slab(begin, end, std::max(begin - 1, 0), std::min(end + 1, extent));
              else
                sum += slab(begin, end, begin + 1, end == extent ? end : end - 1);
            }
          // The implicit barrier of omp for separates the colours.
        }
      return sum;
    }

    // The vector width the loop tails are written for (AVX-512 doubles; correct for any width).
    constexpr int lanes = 8;

    // Sums step(i, live) over i in [0, count) without a scalar remainder: the last, partial
    // vector is run as a full one over [count - lanes, count) with the lanes already done passed
    // live = false (they must add nothing; a remainder of up to 7 scalar bonds per loop cost as
    // much as a tenth of the vectors).
    template <class Step>
    __attribute__((always_inline)) inline double vector_loop(int count, Step &&step)
    {
      double sum = 0;
      if (count < lanes)
        {
          for (int i = 0; i < count; ++i)
            sum += step(i, true);
          return sum;
        }
      const int full = count - count % lanes;
#pragma omp simd reduction(+ : sum)
      for (int i = 0; i < full; ++i)
        sum += step(i, true);
      if (full < count)
        {
          const int first = count - lanes;
#pragma omp simd reduction(+ : sum)
          for (int l = 0; l < lanes; ++l)
            sum += step(first + l, first + l >= full);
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

  template <bool classic, bool volumetric, bool tangential, bool j2, bool conjugate>
  double ElasticRowKernel::compute(const LatticeStiffness &k, const VectorField &u, VectorField &f,
                                   const PlasticStrains &plastic)
  {
    static_assert(!j2 || (!classic && !tangential), "j2 rows: objective springs, no tangential cell term");
    static_assert(j2 || !conjugate, "the conjugate is of the plastic strains");
    const double *const P = plastic.strain;
    double *const Cj = plastic.conjugate;
    // X . e_p X / l0 of the bond from sphere i of a row to sphere i + off (the mean of their
    // plastic strains), from the row's component pointers p[q] = P + q N + row. (By component,
    // each contiguous: the loops vectorise with plain loads. 6 per sphere interleaved kept every
    // j2 loop scalar, and indices q N + row + i instead of row pointers became gathers.)
    const std::size_t N = k.lattice().n_spheres();
    auto plastic_length = [](const double *const p[6], int i, std::ptrdiff_t off, const double c[6])
                            __attribute__((always_inline)) {
                              return c[0] * (p[0][i] + p[0][i + off]) + c[1] * (p[1][i] + p[1][i + off]) +
                                     c[2] * (p[2][i] + p[2][i + off]) + c[3] * (p[3][i] + p[3][i + off]) +
                                     c[4] * (p[4][i] + p[4][i + off]) + c[5] * (p[5][i] + p[5][i + off]);
                            };
    const CubicLattice &lattice = k.lattice();
    const int nx = lattice.n()[0], ny = lattice.n()[1], nz = lattice.n()[2];
    const double L = lattice.spacing();
    const std::uint8_t *codes = k.bond_codes().data();
    const std::uint8_t *row_codes = k.row_interior_bond_codes().data();
    const std::size_t n_rows = static_cast<std::size_t>(ny) * nz;
    const double *kn_table = k.normal_table().data();
    const double *ks_table = k.tangential_table().data();
    const std::uint8_t *cell_codes = k.cell_codes().data();
    const double *vol_table = k.volumetric_table().data();
    const double inv_4L = 0.25 / L;
    const std::size_t plane = static_cast<std::size_t>(nx) * ny;
    const double *ux = u.x.data(), *uy = u.y.data(), *uz = u.z.data();
    double *fx = f.x.data(), *fy = f.y.data(), *fz = f.z.data();

    static thread_local RowBuffers buffers;
    auto zero_row = [&](int j, int kz) {
      const std::size_t row = static_cast<std::size_t>(nx) * (j + static_cast<std::size_t>(ny) * kz);
      std::fill(fx + row, fx + row + nx, 0.0);
      std::fill(fy + row, fy + row + nx, 0.0);
      std::fill(fz + row, fz + row + nx, 0.0);
    };

    // A row's bonds in one direction: count, neighbour offset, geometry, expanded stiffness.
    struct Direction
    {
      int count = 0;
      std::ptrdiff_t off = 0;
      double X[3] = {0, 0, 0}, l0 = 0, n[3] = {0, 0, 0};
      double *kn = nullptr, *ks = nullptr;
      // j2: X . e_p X / l0 = sum_q c_q (e_p,a + e_p,b)_q for the mean plastic strain of the two
      // spheres, and -dW/de_p of each sphere = axial w_q (X (x) X / (2 l0), xx yy zz yz xz xy).
      double c[6] = {0, 0, 0, 0, 0, 0}, w[6] = {0, 0, 0, 0, 0, 0};
    };
    auto direction = [&](int d, std::size_t row, double *kn, double *ks) {
      Direction D;
      const auto &e = CubicLattice::directions()[d];
      D.count = nx - e[0], D.off = lattice.offset(d);
      for (int c = 0; c < 3; ++c)
        D.X[c] = L * e[c];
      D.l0 = std::sqrt(D.X[0] * D.X[0] + D.X[1] * D.X[1] + D.X[2] * D.X[2]);
      for (int c = 0; c < 3; ++c)
        D.n[c] = D.X[c] / D.l0;
      const double h = 0.5 / D.l0;
      const double XX[6] = {D.X[0] * D.X[0], D.X[1] * D.X[1], D.X[2] * D.X[2],
                            D.X[1] * D.X[2], D.X[0] * D.X[2], D.X[0] * D.X[1]};
      for (int q = 0; q < 6; ++q)
        D.w[q] = h * XX[q], D.c[q] = (q < 3 ? 1.0 : 2.0) * h * XX[q];
      const std::uint8_t *c = codes + d * N + row;
      // The row's end codes are the only ones read from an interior row; they are not in a
      // stream the hardware prefetches, and waiting for them cost a tenth of the bond time.
      __builtin_prefetch(c + nx), __builtin_prefetch(c + nx + D.count - 1);
      const std::uint8_t interior = row_codes[d * n_rows + row / nx];
      D.kn = kn, D.ks = ks;
      expand_codes(c, D.count, interior, kn_table, kn);
      if constexpr (classic)
        expand_codes(c, D.count, interior, ks_table, ks);
      return D;
    };
    // The bonds of row (j, kz): along the row through a buffer; the others two directions with
    // the same x component (so the same count) and different target rows to a loop, so that the
    // own sphere's force is written once for both.
    auto row_bonds = [&](int j, int kz, std::size_t row, double *scratch) -> double {
      double energy = 0;
      // j2: the row's plastic strain and conjugate components.
      const double *Pr[6] = {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
      double *Cr[6] = {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
      if constexpr (j2)
        for (std::size_t q = 0; q < 6; ++q)
          {
            Pr[q] = P + q * N + row;
            if constexpr (conjugate)
              Cr[q] = Cj + q * N + row;
          }
      const double *ax = ux + row, *ay = uy + row, *az = uz + row;
      double *sx = fx + row, *sy = fy + row, *sz = fz + row;
      // Directions not along the row waiting for a partner, by x component.
      int waiting[2] = {-1, -1};
      for (int d = 0; d < nd; ++d)
        {
          const auto &e = CubicLattice::directions()[d];
          if (j + e[1] < 0 || j + e[1] >= ny || kz + e[2] < 0 || kz + e[2] >= nz)
            continue;
          if (e[1] == 0 && e[2] == 0)
            {
              // Bonds along the row: i and i + 1 both get written, so through a buffer (a lane
              // done twice writes the same values again; only its energy is dropped).
              const Direction D = direction(d, row, scratch, scratch + nx);
              const double *kn = D.kn, *ks = D.ks, *bx = ax + D.off, *by = ay + D.off, *bz = az + D.off;
              const double X[3] = {D.X[0], D.X[1], D.X[2]}, n[3] = {D.n[0], D.n[1], D.n[2]}, l0 = D.l0;
              const double c[6] = {D.c[0], D.c[1], D.c[2], D.c[3], D.c[4], D.c[5]};
              double *gx = scratch + 6 * nx, *gy = gx + nx, *gz = gy + nx, *axial = scratch + 4 * nx;
              energy += vector_loop(D.count, [&](int i, bool live) __attribute__((always_inline)) -> double {
                const double pl = j2 ? plastic_length(Pr, i, 1, c) : 0.0;
                const double w =
                  RowBondLaw::evaluate<classic, j2>(bx[i] - ax[i], by[i] - ay[i], bz[i] - az[i], X, l0, n, kn[i],
                                                    classic ? ks[i] : 0.0, gx[i], gy[i], gz[i], pl, axial[i]);
                return live ? w : 0.0;
              });
              double *tx = sx + D.off, *ty = sy + D.off, *tz = sz + D.off;
#pragma omp simd
              for (int i = 0; i < D.count; ++i)
                sx[i] += gx[i], sy[i] += gy[i], sz[i] += gz[i];
#pragma omp simd
              for (int i = 0; i < D.count; ++i)
                tx[i] -= gx[i], ty[i] -= gy[i], tz[i] -= gz[i];
              if constexpr (conjugate)
                {
                  // Along x only the xx component is not zero.
                  double *own = Cr[0], *next = own + 1;
                  const double w0 = D.w[0];
#pragma omp simd
                  for (int i = 0; i < D.count; ++i)
                    own[i] += axial[i] * w0;
#pragma omp simd
                  for (int i = 0; i < D.count; ++i)
                    next[i] += axial[i] * w0;
                }
              continue;
            }
          int &partner = waiting[e[0]];
          if (partner < 0)
            {
              partner = d;
              continue;
            }
          const Direction A = direction(partner, row, scratch, scratch + nx);
          const Direction B = direction(d, row, scratch + 2 * nx, scratch + 3 * nx);
          partner = -1;
          const double *knA = A.kn, *ksA = A.ks, *knB = B.kn, *ksB = B.ks;
          const double *bxA = ax + A.off, *byA = ay + A.off, *bzA = az + A.off;
          const double *bxB = ax + B.off, *byB = ay + B.off, *bzB = az + B.off;
          double *txA = sx + A.off, *tyA = sy + A.off, *tzA = sz + A.off;
          double *txB = sx + B.off, *tyB = sy + B.off, *tzB = sz + B.off;
          const double XA[3] = {A.X[0], A.X[1], A.X[2]}, nA[3] = {A.n[0], A.n[1], A.n[2]}, l0A = A.l0;
          const double XB[3] = {B.X[0], B.X[1], B.X[2]}, nB[3] = {B.n[0], B.n[1], B.n[2]}, l0B = B.l0;
          const double cA[6] = {A.c[0], A.c[1], A.c[2], A.c[3], A.c[4], A.c[5]};
          const double cB[6] = {B.c[0], B.c[1], B.c[2], B.c[3], B.c[4], B.c[5]};
          const double wA[6] = {A.w[0], A.w[1], A.w[2], A.w[3], A.w[4], A.w[5]};
          const double wB[6] = {B.w[0], B.w[1], B.w[2], B.w[3], B.w[4], B.w[5]};
          const std::ptrdiff_t offA = A.off, offB = B.off;
          energy += vector_loop(A.count, [&](int i, bool live) __attribute__((always_inline)) -> double {
            double gxA, gyA, gzA, gxB, gyB, gzB, axialA = 0, axialB = 0;
            const double ax_i = ax[i], ay_i = ay[i], az_i = az[i];
            const double plA = j2 ? plastic_length(Pr, i, offA, cA) : 0.0;
            const double plB = j2 ? plastic_length(Pr, i, offB, cB) : 0.0;
            const double w =
              RowBondLaw::evaluate<classic, j2>(bxA[i] - ax_i, byA[i] - ay_i, bzA[i] - az_i, XA, l0A, nA,
                                                live ? knA[i] : 0.0, classic && live ? ksA[i] : 0.0, gxA, gyA, gzA,
                                                plA, axialA) +
              RowBondLaw::evaluate<classic, j2>(bxB[i] - ax_i, byB[i] - ay_i, bzB[i] - az_i, XB, l0B, nB,
                                                live ? knB[i] : 0.0, classic && live ? ksB[i] : 0.0, gxB, gyB, gzB,
                                                plB, axialB);
            sx[i] += gxA + gxB, sy[i] += gyA + gyB, sz[i] += gzA + gzB;
            txA[i] -= gxA, tyA[i] -= gyA, tzA[i] -= gzA;
            txB[i] -= gxB, tyB[i] -= gyB, tzB[i] -= gzB;
            if constexpr (conjugate)
              {
                // Six calls, not a loop over q: GCC does not vectorise a loop holding a loop.
                auto add = [&](int q) __attribute__((always_inline)) {
                  const double hA = axialA * wA[q], hB = axialB * wB[q];
                  Cr[q][i] += hA + hB;
                  Cr[q][i + offA] += hA;
                  Cr[q][i + offB] += hB;
                };
                add(0), add(1), add(2), add(3), add(4), add(5);
              }
            return w;
          });
        }
      // A direction left without a partner (rows on the y and z faces).
      for (int partner : waiting)
        if (partner >= 0)
          {
            const Direction D = direction(partner, row, scratch, scratch + nx);
            const double *kn = D.kn, *ks = D.ks, *bx = ax + D.off, *by = ay + D.off, *bz = az + D.off;
            double *tx = sx + D.off, *ty = sy + D.off, *tz = sz + D.off;
            const double X[3] = {D.X[0], D.X[1], D.X[2]}, n[3] = {D.n[0], D.n[1], D.n[2]}, l0 = D.l0;
            const double c[6] = {D.c[0], D.c[1], D.c[2], D.c[3], D.c[4], D.c[5]};
            const double wq[6] = {D.w[0], D.w[1], D.w[2], D.w[3], D.w[4], D.w[5]};
            const std::ptrdiff_t off = D.off;
            energy += vector_loop(D.count, [&](int i, bool live) __attribute__((always_inline)) -> double {
              double gx, gy, gz, axial = 0;
              const double pl = j2 ? plastic_length(Pr, i, off, c) : 0.0;
              const double w =
                RowBondLaw::evaluate<classic, j2>(bx[i] - ax[i], by[i] - ay[i], bz[i] - az[i], X, l0, n,
                                                  live ? kn[i] : 0.0, classic && live ? ks[i] : 0.0, gx, gy, gz, pl,
                                                  axial);
              sx[i] += gx, sy[i] += gy, sz[i] += gz;
              tx[i] -= gx, ty[i] -= gy, tz[i] -= gz;
              if constexpr (conjugate)
                {
                  auto add = [&](int q) __attribute__((always_inline)) {
                    const double h = axial * wq[q];
                    Cr[q][i] += h;
                    Cr[q][i + off] += h;
                  };
                  add(0), add(1), add(2), add(3), add(4), add(5);
                }
              return w;
            });
          }
      return 0.5 * energy;
    };

    // The cells whose x-lower, y-lower, z-lower corners are in row (j, kz) (j < ny - 1, kz < nz - 1).
    auto row_cells = [&](std::size_t row, double *g) -> double {
      const int count = nx - 1;
      // Corner (a): offset (a & 1) along x, then y (a >> 1 & 1) and z (a >> 2 & 1).
      const std::size_t yz[4] = {row, row + nx, row + plane, row + plane + nx};
      // g: per cell, the forces on its x-lower and x-upper corners of each (y, z) pair.
      double energy = 0;
      if constexpr (!tangential)
        {
          // Volumetric cells written out so that the loop vectorises: G from the corner
          // sums, theta = det(I + G) - 1 without cancellation, P = K theta cof(I + G). The
          // first loop leaves per cell the 9 coefficients c_iJ = K theta cof(F)_iJ / (4 L) in
          // a buffer, cell i at index i + 1 of each of its 9 rows (zero at 0 and nx); the second
          // adds to each sphere the forces of the two cells of the row it is a corner of (x-lower
          // corner of cell i, x-upper corner of cell i - 1), so that each force is written once
          // (the x-upper corners through a buffer and a second pass cost a sixth of the cells).
          const std::size_t stride = nx + 1;
          double *const modulus = g + 9 * stride;
          expand_codes(cell_codes + row, count, k.row_interior_cell_codes()[row / nx], vol_table, modulus);
          // Rows of the 8 corners (lower in x; the upper corner of cell i is i + 1), as plain
          // pointers so that the loop keeps them in registers.
          const double *x0 = ux + yz[0], *x2 = ux + yz[1], *x4 = ux + yz[2], *x6 = ux + yz[3];
          const double *y0 = uy + yz[0], *y2 = uy + yz[1], *y4 = uy + yz[2], *y6 = uy + yz[3];
          const double *z0 = uz + yz[0], *z2 = uz + yz[1], *z4 = uz + yz[2], *z6 = uz + yz[3];
          double *const C[9] = {g,          g + stride,     g + 2 * stride, g + 3 * stride, g + 4 * stride,
                                g + 5 * stride, g + 6 * stride, g + 7 * stride, g + 8 * stride};
          for (double *c : C)
            c[0] = c[nx] = 0.0;
          // (i is passed, not captured: a captured loop index keeps the loop scalar.) A lane that
          // must add nothing has a zero modulus and keeps the buffer's value.
          // (always_inline: GCC otherwise calls the large body once per cell, unvectorised.)
          energy += vector_loop(count, [&](int i, bool live) __attribute__((always_inline)) -> double {
            // G[c][J] = sum over corners of u_c s_J / (4 L).
            auto gradient = [inv_4L](int i, const double *r0, const double *r2, const double *r4, const double *r6,
                                     double &g0, double &g1, double &g2) {
              const double u0 = r0[i], u1 = r0[i + 1], u2 = r2[i], u3 = r2[i + 1], u4 = r4[i], u5 = r4[i + 1],
                           u6 = r6[i], u7 = r6[i + 1];
              // From the x differences and the x pair sums: 17 additions instead of 21.
              const double s01 = u0 + u1, s23 = u2 + u3, s45 = u4 + u5, s67 = u6 + u7;
              g0 = ((u1 - u0) + (u3 - u2) + ((u5 - u4) + (u7 - u6))) * inv_4L;
              g1 = ((s23 - s01) + (s67 - s45)) * inv_4L;
              g2 = ((s45 - s01) + (s67 - s23)) * inv_4L;
            };
            double G00, G01, G02, G10, G11, G12, G20, G21, G22;
            gradient(i, x0, x2, x4, x6, G00, G01, G02);
            gradient(i, y0, y2, y4, y6, G10, G11, G12);
            gradient(i, z0, z2, z4, z6, G20, G21, G22);
            const double trace = G00 + G11 + G22;
            const double trace_square = G00 * G00 + G11 * G11 + G22 * G22 + 2 * (G01 * G10 + G02 * G20 + G12 * G21);
            const double det =
              G00 * (G11 * G22 - G12 * G21) - G01 * (G10 * G22 - G12 * G20) + G02 * (G10 * G21 - G11 * G20);
            const double theta = trace + 0.5 * (trace * trace - trace_square) + det;
            const double F00 = 1 + G00, F11 = 1 + G11, F22 = 1 + G22;
            const double K = live ? modulus[i] : 0.0;
            const double scale = K * theta * inv_4L;
            // The force on corner a is -(c_i . s_a).
            const double c[9] = {scale * (F11 * F22 - G12 * G21), scale * (G12 * G20 - G10 * F22),
                                 scale * (G10 * G21 - F11 * G20), scale * (G02 * G21 - G01 * F22),
                                 scale * (F00 * F22 - G02 * G20), scale * (G01 * G20 - F00 * G21),
                                 scale * (G01 * G12 - G02 * F11), scale * (G02 * G10 - F00 * G12),
                                 scale * (F00 * F11 - G01 * G10)};
            for (int m = 0; m < 9; ++m)
              C[m][i + 1] = live ? c[m] : C[m][i + 1];
            return 0.5 * K * theta * theta;
          });
          // Sphere i of the y, z pairs 0 (row), 1 (+y), 2 (+z), 3 (+y +z): x-lower corner 0, 2, 4,
          // 6 of cell i (coefficients a, b, e of a component at i + 1) and x-upper corner 1, 3,
          // 5, 7 of cell i - 1 (at i).
          double *const f0[3] = {fx + yz[0], fy + yz[0], fz + yz[0]}, *const f2[3] = {fx + yz[1], fy + yz[1], fz + yz[1]};
          double *const f4[3] = {fx + yz[2], fy + yz[2], fz + yz[2]}, *const f6[3] = {fx + yz[3], fy + yz[3], fz + yz[3]};
          for (int comp = 0; comp < 3; ++comp)
            {
              const double *A = C[3 * comp], *B = C[3 * comp + 1], *E = C[3 * comp + 2];
              double *r0 = f0[comp], *r2 = f2[comp], *r4 = f4[comp], *r6 = f6[comp];
#pragma omp simd
              for (int i = 0; i < nx; ++i)
                {
                  const double a = A[i + 1], b = B[i + 1], e = E[i + 1], ap = A[i], bp = B[i], ep = E[i];
                  r0[i] += (a + b + e) + (-ap + bp + ep);
                  r2[i] += (a - b + e) + (-ap - bp + ep);
                  r4[i] += (a + b - e) + (-ap + bp - ep);
                  r6[i] += (a - b - e) + (-ap - bp - ep);
                }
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
    };

    // One pass over the rows: a row's bonds and then its cells, while the rows they read and
    // write are still in cache (the cells as a second pass re-streamed u and f).
    const std::uint8_t *row_has_terms = k.row_has_terms().data();
    return for_each_row(ny, nz, zero_row, [&](int j, int kz) -> double {
      // A row without bonds or cells (a void's empty sites) has nothing to add: its forces are
      // zeroed by zero_row, and the rows bonded to it own those bonds.
      if (!row_has_terms[j + static_cast<std::size_t>(ny) * kz])
        return 0.0;
      const std::size_t row = static_cast<std::size_t>(nx) * (j + static_cast<std::size_t>(ny) * kz);
      double *const scratch = buffers.get(25, nx);
      double energy = row_bonds(j, kz, row, scratch);
      if constexpr (volumetric || tangential)
        if (j < ny - 1 && kz < nz - 1)
          energy += row_cells(row, scratch);
      return energy;
    });
  }

  template double ElasticRowKernel::compute<true, false, false>(const LatticeStiffness &, const VectorField &, VectorField &,
                                                              const PlasticStrains &);
  template double ElasticRowKernel::compute<false, false, false>(const LatticeStiffness &, const VectorField &, VectorField &,
                                                              const PlasticStrains &);
  template double ElasticRowKernel::compute<false, true, false>(const LatticeStiffness &, const VectorField &, VectorField &,
                                                              const PlasticStrains &);
  template double ElasticRowKernel::compute<false, false, true>(const LatticeStiffness &, const VectorField &, VectorField &,
                                                              const PlasticStrains &);
  template double ElasticRowKernel::compute<false, true, true>(const LatticeStiffness &, const VectorField &, VectorField &,
                                                              const PlasticStrains &);
  template double ElasticRowKernel::compute<false, false, false, true, false>(const LatticeStiffness &, const VectorField &,
                                                                              VectorField &, const PlasticStrains &);
  template double ElasticRowKernel::compute<false, false, false, true, true>(const LatticeStiffness &, const VectorField &,
                                                                             VectorField &, const PlasticStrains &);
  template double ElasticRowKernel::compute<false, true, false, true, false>(const LatticeStiffness &, const VectorField &,
                                                                             VectorField &, const PlasticStrains &);
  template double ElasticRowKernel::compute<false, true, false, true, true>(const LatticeStiffness &, const VectorField &,
                                                                            VectorField &, const PlasticStrains &);
} // namespace dsem
