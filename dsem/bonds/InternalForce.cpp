#include "dsem/bonds/InternalForce.h"

#include "dsem/bonds/CellTerms.h"

#include <cmath>

namespace dsem
{
  namespace
  {
    constexpr int nd = CubicLattice::n_directions;

    struct BondGeometry
    {
      std::array<double, 3> offset; // reference bond vector L e_d
      double length;                // reference length
      std::array<double, 3> normal; // unit reference direction
    };

    std::array<BondGeometry, nd> bond_geometry(double L)
    {
      std::array<BondGeometry, nd> g;
      for (int d = 0; d < nd; ++d)
        {
          const auto &e = CubicLattice::directions()[d];
          g[d].offset = {{L * e[0], L * e[1], L * e[2]}};
          g[d].length = L * std::sqrt(double(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
          for (int c = 0; c < 3; ++c)
            g[d].normal[c] = g[d].offset[c] / g[d].length;
        }
      return g;
    }

    // Force on i from one bond given the relative displacement du = u_j - u_i; returns its energy.
    template <bool classic>
    inline double bond_law(const BondGeometry &g, double kn, double ks, const double du[3], double f[3])
    {
      if constexpr (classic)
        {
          // Linear pair spring on centre displacements.
          const double dn = g.normal[0] * du[0] + g.normal[1] * du[1] + g.normal[2] * du[2];
          double t[3];
          for (int c = 0; c < 3; ++c)
            t[c] = du[c] - dn * g.normal[c];
          for (int c = 0; c < 3; ++c)
            f[c] = kn * dn * g.normal[c] + ks * t[c];
          return 0.5 * (kn * dn * dn + ks * (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]));
        }
      else
        {
          // Central spring on the current length; the elongation is formed without cancellation.
          (void)ks;
          const double d[3] = {g.offset[0] + du[0], g.offset[1] + du[1], g.offset[2] + du[2]};
          const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
          const double elongation =
            (2 * (g.offset[0] * du[0] + g.offset[1] * du[1] + g.offset[2] * du[2]) + du[0] * du[0] + du[1] * du[1] +
             du[2] * du[2]) /
            (length + g.length);
          const double scale = kn * elongation / length;
          for (int c = 0; c < 3; ++c)
            f[c] = scale * d[c];
          return 0.5 * kn * elongation * elongation;
        }
    }

    // dW/dF of one cell (objective model); returns its energy.
    template <bool volumetric, bool tangential>
    inline double cell_law(const LatticeStiffness &k, std::size_t cell, const CellTerms::Matrix &G, CellTerms::Matrix &P)
    {
      double W = 0;
      if constexpr (volumetric)
        W += CellTerms::add_volumetric(G, k.volumetric(cell), P);
      if constexpr (tangential)
        W += CellTerms::add_tangential(G, k.cell_tangential(cell), P);
      return W;
    }

    template <bool classic, bool volumetric, bool tangential>
    double compute_forces(const LatticeStiffness &k, const VectorField &u, VectorField &f)
    {
      const CubicLattice &lattice = k.lattice();
      const std::size_t n = lattice.n_spheres();
      const auto geometry = bond_geometry(lattice.spacing());
      const auto &codes = k.bond_codes();
      const auto &kn_table = k.normal_table();
      const auto &ks_table = k.tangential_table();
      std::array<std::ptrdiff_t, nd> offset;
      for (int d = 0; d < nd; ++d)
        offset[d] = lattice.offset(d);
      f.fill(0.0);
      double W = 0;
      for (std::size_t s = 0; s < n; ++s)
        for (int d = 0; d < nd; ++d)
          {
            const std::uint8_t code = codes[nd * s + d];
            if (!code)
              continue;
            const std::size_t j = s + offset[d];
            const double du[3] = {u.x[j] - u.x[s], u.y[j] - u.y[s], u.z[j] - u.z[s]};
            double fb[3];
            W += bond_law<classic>(geometry[d], kn_table[code], ks_table[code], du, fb);
            f.x[s] += fb[0], f.y[s] += fb[1], f.z[s] += fb[2];
            f.x[j] -= fb[0], f.y[j] -= fb[1], f.z[j] -= fb[2];
          }
      if constexpr (volumetric || tangential)
        {
          const double inv_4L = 0.25 / lattice.spacing();
          const auto &cell_codes = k.cell_codes();
          for (std::size_t c = 0; c < n; ++c)
            {
              if (!cell_codes[c])
                continue;
              const auto corners = lattice.cell_spheres(c);
              double uc[8][3];
              for (int a = 0; a < 8; ++a)
                uc[a][0] = u.x[corners[a]], uc[a][1] = u.y[corners[a]], uc[a][2] = u.z[corners[a]];
              const CellTerms::Matrix G = CellTerms::displacement_gradient(uc, inv_4L);
              CellTerms::Matrix P{};
              W += cell_law<volumetric, tangential>(k, c, G, P);
              for (int a = 0; a < 8; ++a)
                {
                  const double s0 = CellTerms::sign(a, 0) * inv_4L, s1 = CellTerms::sign(a, 1) * inv_4L,
                               s2 = CellTerms::sign(a, 2) * inv_4L;
                  const std::size_t q = corners[a];
                  f.x[q] -= P[0][0] * s0 + P[0][1] * s1 + P[0][2] * s2;
                  f.y[q] -= P[1][0] * s0 + P[1][1] * s1 + P[1][2] * s2;
                  f.z[q] -= P[2][0] * s0 + P[2][1] * s1 + P[2][2] * s2;
                }
            }
        }
      return W;
    }
  } // namespace

  InternalForce::InternalForce(const LatticeStiffness &stiffness) : stiffness_(stiffness) {}

  double InternalForce::compute(const VectorField &u, VectorField &f) const
  {
    const LatticeStiffness &k = stiffness_;
    if (k.model() == StiffnessModel::classic)
      return compute_forces<true, false, false>(k, u, f);
    const bool vol = k.has_cell_volumetric(), tan = k.has_cell_tangential();
    if (vol && tan)
      return compute_forces<false, true, true>(k, u, f);
    if (vol)
      return compute_forces<false, true, false>(k, u, f);
    if (tan)
      return compute_forces<false, false, true>(k, u, f);
    return compute_forces<false, false, false>(k, u, f);
  }

  std::array<double, 3> InternalForce::bond_force(const VectorField &u, std::size_t s, int d) const
  {
    const LatticeStiffness &k = stiffness_;
    const CubicLattice &lattice = k.lattice();
    if (!lattice.has_bond(s, d))
      return {{0, 0, 0}};
    const auto geometry = bond_geometry(lattice.spacing());
    const std::size_t j = s + lattice.offset(d);
    const double du[3] = {u.x[j] - u.x[s], u.y[j] - u.y[s], u.z[j] - u.z[s]};
    double fb[3];
    if (k.model() == StiffnessModel::classic)
      bond_law<true>(geometry[d], k.normal(s, d), k.tangential(s, d), du, fb);
    else
      bond_law<false>(geometry[d], k.normal(s, d), 0.0, du, fb);
    return {{fb[0], fb[1], fb[2]}};
  }

  void InternalForce::sphere_stress(const VectorField &u, const std::vector<double> &volume,
                                    std::vector<double> &stress) const
  {
    const LatticeStiffness &k = stiffness_;
    const CubicLattice &lattice = k.lattice();
    const std::size_t n = lattice.n_spheres();
    const auto geometry = bond_geometry(lattice.spacing());
    stress.assign(9 * n, 0.0);
    for (std::size_t s = 0; s < n; ++s)
      for (int d = 0; d < nd; ++d)
        {
          if (!lattice.has_bond(s, d))
            continue;
          const std::size_t j = s + lattice.offset(d);
          const std::array<double, 3> fb = bond_force(u, s, d);
          const double x[3] = {geometry[d].offset[0] + u.x[j] - u.x[s], geometry[d].offset[1] + u.y[j] - u.y[s],
                               geometry[d].offset[2] + u.z[j] - u.z[s]};
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
              {
                const double v = 0.5 * fb[a] * x[b];
                stress[9 * s + 3 * a + b] += v;
                stress[9 * j + 3 * a + b] += v;
              }
        }
    if (k.model() == StiffnessModel::objective && (k.has_cell_volumetric() || k.has_cell_tangential()))
      {
        const double L = lattice.spacing(), inv_4L = 0.25 / L;
        for (std::size_t c = 0; c < n; ++c)
          {
            if (!k.cell_codes()[c])
              continue;
            const auto corners = lattice.cell_spheres(c);
            double uc[8][3];
            for (int a = 0; a < 8; ++a)
              uc[a][0] = u.x[corners[a]], uc[a][1] = u.y[corners[a]], uc[a][2] = u.z[corners[a]];
            const CellTerms::Matrix G = CellTerms::displacement_gradient(uc, inv_4L);
            CellTerms::Matrix P{};
            if (k.has_cell_volumetric())
              CellTerms::add_volumetric(G, k.volumetric(c), P);
            if (k.has_cell_tangential())
              CellTerms::add_tangential(G, k.cell_tangential(c), P);
            // Cell virial -sum_a f_a (x) x_a with f_a = -P s_a / (4L), x_a relative to the centre.
            double virial[3][3] = {};
            for (int a = 0; a < 8; ++a)
              {
                double fa[3], xa[3];
                for (int i = 0; i < 3; ++i)
                  {
                    fa[i] = -(P[i][0] * CellTerms::sign(a, 0) + P[i][1] * CellTerms::sign(a, 1) +
                              P[i][2] * CellTerms::sign(a, 2)) * inv_4L;
                    xa[i] = 0.5 * L * CellTerms::sign(a, i) + uc[a][i];
                  }
                for (int i = 0; i < 3; ++i)
                  for (int j = 0; j < 3; ++j)
                    virial[i][j] -= fa[i] * xa[j];
              }
            for (int a = 0; a < 8; ++a)
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                  stress[9 * corners[a] + 3 * i + j] += virial[i][j] / 8.0;
          }
      }
    for (std::size_t s = 0; s < n; ++s)
      for (int c = 0; c < 9; ++c)
        stress[9 * s + c] /= volume[s];
  }
} // namespace dsem
