#include "dsem/bonds/InternalForce.h"

#include "dsem/bonds/CellTerms.h"
#include "dsem/bonds/ElasticRowKernel.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace dsem
{
  namespace
  {
    constexpr int nd = CubicLattice::n_directions;

    enum class Plastic
    {
      none,
      j2,
      spring
    };

    struct BondGeometry
    {
      std::array<double, 3> offset; // reference bond vector X = L e_d
      double length;                // reference length l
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

    // e_bar X for the mean of two plastic strains (6 components each).
    inline void plastic_offset(const double *p, const double *q, const std::array<double, 3> &X, double out[3])
    {
      double e[6];
      for (int c = 0; c < 6; ++c)
        e[c] = 0.5 * (p[c] + q[c]);
      out[0] = e[0] * X[0] + e[5] * X[1] + e[4] * X[2];
      out[1] = e[5] * X[0] + e[1] * X[1] + e[3] * X[2];
      out[2] = e[4] * X[0] + e[3] * X[1] + e[2] * X[2];
    }

    // Adds a * (X (x) Y + Y (x) X) / 2 to a symmetric tensor (xx yy zz yz xz xy).
    inline void add_symmetric_product(double a, const double X[3], const double Y[3], double *out)
    {
      out[0] += a * X[0] * Y[0], out[1] += a * X[1] * Y[1], out[2] += a * X[2] * Y[2];
      out[3] += 0.5 * a * (X[1] * Y[2] + X[2] * Y[1]);
      out[4] += 0.5 * a * (X[0] * Y[2] + X[2] * Y[0]);
      out[5] += 0.5 * a * (X[0] * Y[1] + X[1] * Y[0]);
    }

    // One bond: force on i (towards j when stretched) and its energy; du = u_j - u_i.
    // `plastic`: j2 -> e_bar X (3 values); spring -> pointers to committed/trial elongation.
    template <bool classic, Plastic P, bool want_stretch = false>
    inline double bond_law(const BondGeometry &g, double kn, double ks, const double du[3], double f[3],
                           const double *j2_offset, double spring_committed, double *spring_trial, double yield_strain,
                           double &plastic_work, double &stretch, double *axial_force = nullptr)
    {
      if constexpr (classic)
        {
          double due[3] = {du[0], du[1], du[2]};
          if constexpr (P == Plastic::j2)
            for (int c = 0; c < 3; ++c)
              due[c] -= j2_offset[c];
          double dn = g.normal[0] * due[0] + g.normal[1] * due[1] + g.normal[2] * due[2];
          if constexpr (want_stretch)
            stretch = (g.normal[0] * du[0] + g.normal[1] * du[1] + g.normal[2] * du[2]) / g.length;
          double t[3];
          for (int c = 0; c < 3; ++c)
            t[c] = due[c] - dn * g.normal[c];
          if constexpr (P == Plastic::spring)
            {
              const double yield = kn * g.length * yield_strain;
              double elastic = dn - spring_committed, force = kn * elastic;
              double p = spring_committed;
              if (std::abs(force) > yield)
                {
                  p = dn - std::copysign(yield / kn, force);
                  plastic_work += yield * std::abs(p - spring_committed);
                  elastic = dn - p;
                  force = kn * elastic;
                }
              *spring_trial = p;
              dn = elastic;
            }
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
          double elongation =
            (2 * (g.offset[0] * du[0] + g.offset[1] * du[1] + g.offset[2] * du[2]) + du[0] * du[0] + du[1] * du[1] +
             du[2] * du[2]) /
            (length + g.length);
          if constexpr (want_stretch)
            stretch = elongation / g.length;
          // j2: the spring's rest length is the bond's length under the plastic strain alone,
          // l_p^2 = l0^2 + 2 X . e_p X (e_p a Green-Lagrange strain, as the sphere strains are),
          // so that any purely plastic deformation leaves it unstressed, however large; taking
          // l0 + X . e_p X / l0 instead hardened the lattice spuriously by ~E eps^2 / 2 (doubling
          // the flow stress at 15% strain). dl_p / de_p = X (x) X / l_p: the conjugate's factor.
          double rest_ratio = 1; // l0 / l_p
          if constexpr (P == Plastic::j2)
            {
              const double q = g.offset[0] * j2_offset[0] + g.offset[1] * j2_offset[1] + g.offset[2] * j2_offset[2];
              const double rest = std::sqrt(g.length * g.length + 2 * q);
              elongation -= 2 * q / (g.length + rest); // l_p - l0 without cancellation
              rest_ratio = g.length / rest;
            }
          if constexpr (P == Plastic::spring)
            {
              const double yield = kn * g.length * yield_strain;
              double p = spring_committed;
              const double force = kn * (elongation - p);
              if (std::abs(force) > yield)
                {
                  p = elongation - std::copysign(yield / kn, force);
                  plastic_work += yield * std::abs(p - spring_committed);
                }
              *spring_trial = p;
              elongation -= p;
            }
          const double scale = kn * elongation / length;
          for (int c = 0; c < 3; ++c)
            f[c] = scale * d[c];
          if (axial_force)
            *axial_force = kn * elongation * rest_ratio;
          return 0.5 * kn * elongation * elongation;
        }
    }

    template <bool classic, bool volumetric, bool tangential, Plastic P, bool fracture>
    double compute_forces(const LatticeStiffness &k, const VectorField &u, VectorField &f, InternalForce::Context *ctx)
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
      const double *plastic_strain = nullptr;
      const double *spring_committed = nullptr;
      double *spring_trial = nullptr;
      double yield_strain = 0, plastic_work = 0;
      double *conjugate = nullptr;
      if constexpr (P == Plastic::j2)
        {
          plastic_strain = ctx->trial->plastic_strain.data();
          conjugate = ctx->plastic_conjugate;
        }
      if constexpr (P == Plastic::spring)
        {
          spring_committed = ctx->committed->bond_plastic_elongation.data();
          ctx->trial->bond_plastic_elongation.resize(nd * n);
          spring_trial = ctx->trial->bond_plastic_elongation.data();
          yield_strain = ctx->spring_yield_strain;
        }
      f.fill(0.0);
      double W = 0;
      for (std::size_t s = 0; s < n; ++s)
        for (int d = 0; d < nd; ++d)
          {
            const std::uint8_t code = codes[d * n + s];
            if (!code)
              continue;
            const std::size_t j = s + offset[d];
            const double du[3] = {u.x[j] - u.x[s], u.y[j] - u.y[s], u.z[j] - u.z[s]};
            double fb[3], j2_offset[3] = {0, 0, 0}, stretch = 0, axial = 0;
            if constexpr (P == Plastic::j2)
              plastic_offset(plastic_strain + 6 * s, plastic_strain + 6 * j, geometry[d].offset, j2_offset);
            W += bond_law<classic, P, fracture>(geometry[d], kn_table[code], ks_table[code], du, fb, j2_offset,
                                      P == Plastic::spring ? spring_committed[nd * s + d] : 0.0,
                                      P == Plastic::spring ? spring_trial + nd * s + d : nullptr, yield_strain,
                                      plastic_work, stretch, conjugate ? &axial : nullptr);
            if constexpr (P == Plastic::j2)
              if (conjugate)
                {
                  // The bond sees the mean of the two plastic strains: half of -dW/de_bar to each.
                  const double *X = geometry[d].offset.data();
                  double half[6] = {0, 0, 0, 0, 0, 0};
                  if constexpr (classic)
                    add_symmetric_product(0.5, fb, X, half);
                  else
                    add_symmetric_product(0.5 * axial / geometry[d].length, X, X, half);
                  for (int q = 0; q < 6; ++q)
                    conjugate[6 * s + q] += half[q], conjugate[6 * j + q] += half[q];
                }
            if constexpr (fracture)
              {
                bool breaks = ctx->critical_stretch > 0 && stretch > ctx->critical_stretch;
                if constexpr (P == Plastic::j2)
                  breaks |= ctx->critical_plastic_strain > 0 &&
                            0.5 * (ctx->trial->equivalent_plastic_strain[s] + ctx->trial->equivalent_plastic_strain[j]) >
                              ctx->critical_plastic_strain;
                if (breaks)
                  ctx->candidates->emplace_back(s, d);
              }
            f.x[s] += fb[0], f.y[s] += fb[1], f.z[s] += fb[2];
            f.x[j] -= fb[0], f.y[j] -= fb[1], f.z[j] -= fb[2];
          }
      if constexpr (P == Plastic::spring)
        ctx->plastic_work = plastic_work;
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
              CellTerms::Matrix P_{};
              if constexpr (volumetric)
                W += CellTerms::add_volumetric(G, k.volumetric(c), P_);
              if constexpr (tangential)
                {
                  if constexpr (P == Plastic::j2)
                    {
                      double mean[6] = {0, 0, 0, 0, 0, 0};
                      for (int a = 0; a < 8; ++a)
                        for (int q = 0; q < 6; ++q)
                          mean[q] += plastic_strain[6 * corners[a] + q] / 8.0;
                      double S[6];
                      W += CellTerms::add_tangential(G, k.cell_tangential(c), P_, mean, conjugate ? S : nullptr);
                      if (conjugate)
                        for (int a = 0; a < 8; ++a)
                          for (int q = 0; q < 6; ++q)
                            conjugate[6 * corners[a] + q] += S[q] / 8.0;
                    }
                  else
                    W += CellTerms::add_tangential(G, k.cell_tangential(c), P_);
                }
              for (int a = 0; a < 8; ++a)
                {
                  const double s0 = CellTerms::sign(a, 0) * inv_4L, s1 = CellTerms::sign(a, 1) * inv_4L,
                               s2 = CellTerms::sign(a, 2) * inv_4L;
                  const std::size_t q = corners[a];
                  f.x[q] -= P_[0][0] * s0 + P_[0][1] * s1 + P_[0][2] * s2;
                  f.y[q] -= P_[1][0] * s0 + P_[1][1] * s1 + P_[1][2] * s2;
                  f.z[q] -= P_[2][0] * s0 + P_[2][1] * s1 + P_[2][2] * s2;
                }
            }
        }
      return W;
    }

    template <Plastic P, bool fracture>
    InternalForce::Kernel kernel_for(const LatticeStiffness &k)
    {
      if (k.model() == StiffnessModel::classic)
        return &compute_forces<true, false, false, P, fracture>;
      const bool vol = k.has_cell_volumetric(), tan = k.has_cell_tangential();
      if (vol && tan)
        return &compute_forces<false, true, true, P, fracture>;
      if (vol)
        return &compute_forces<false, true, false, P, fracture>;
      if (tan)
        return &compute_forces<false, false, true, P, fracture>;
      return &compute_forces<false, false, false, P, fracture>;
    }

    template <Plastic P>
    InternalForce::Kernel kernel_for(const LatticeStiffness &k, bool fracture)
    {
      return fracture ? kernel_for<P, true>(k) : kernel_for<P, false>(k);
    }

    template <bool classic, bool volumetric, bool tangential>
    double row_kernel(const LatticeStiffness &k, const VectorField &u, VectorField &f, InternalForce::Context *)
    {
      return ElasticRowKernel::compute<classic, volumetric, tangential>(k, u, f);
    }

    // j2 on objective springs without a tangential cell term: the row kernel with the plastic
    // strains (and the conjugate when it is asked for).
    // The row kernel takes the plastic strains and the conjugate by component; LatticeState keeps
    // 6 per sphere. They are transposed here, over the rows a bond touches only (a tube's bore,
    // most of its lattice, is skipped). The kernel then vectorises; reading and writing 6 per
    // sphere interleaved kept it scalar (4x the elastic kernel's time per sphere on a j2 tube).
    template <bool volumetric>
    double j2_row_kernel(const LatticeStiffness &k, const VectorField &u, VectorField &f, InternalForce::Context *ctx)
    {
      const CubicLattice &lattice = k.lattice();
      const std::size_t n = lattice.n_spheres(), nx = static_cast<std::size_t>(lattice.n()[0]), n_rows = n / nx;
      const std::uint8_t *bonded = k.row_is_bonded().data();
      static thread_local std::vector<double> strain, conjugate;
      if (strain.size() != 6 * n)
        strain.assign(6 * n, 0.0);
      const double *P = ctx->trial->plastic_strain.data();
      double *C = ctx->plastic_conjugate;
      if (C && conjugate.size() != 6 * n)
        conjugate.assign(6 * n, 0.0);
      double *S = strain.data(), *T = conjugate.data();
#pragma omp parallel for schedule(static)
      for (std::size_t row = 0; row < n_rows; ++row)
        if (bonded[row])
          for (std::size_t s = row * nx; s < (row + 1) * nx; ++s)
            for (std::size_t q = 0; q < 6; ++q)
              {
                S[q * n + s] = P[6 * s + q];
                if (C)
                  T[q * n + s] = 0.0;
              }
      const ElasticRowKernel::PlasticStrains plastic{S, C ? T : nullptr};
      if (!C)
        return ElasticRowKernel::compute<false, volumetric, false, true, false>(k, u, f, plastic);
      const double energy = ElasticRowKernel::compute<false, volumetric, false, true, true>(k, u, f, plastic);
#pragma omp parallel for schedule(static)
      for (std::size_t row = 0; row < n_rows; ++row)
        if (bonded[row])
          for (std::size_t s = row * nx; s < (row + 1) * nx; ++s)
            for (std::size_t q = 0; q < 6; ++q)
              C[6 * s + q] += T[q * n + s];
      return energy;
    }

    InternalForce::Kernel elastic_row_kernel_for(const LatticeStiffness &k)
    {
      if (k.model() == StiffnessModel::classic)
        return &row_kernel<true, false, false>;
      const bool vol = k.has_cell_volumetric(), tan = k.has_cell_tangential();
      if (vol && tan)
        return &row_kernel<false, true, true>;
      if (vol)
        return &row_kernel<false, true, false>;
      if (tan)
        return &row_kernel<false, false, true>;
      return &row_kernel<false, false, false>;
    }
  } // namespace

  InternalForce::InternalForce(const LatticeStiffness &stiffness) : stiffness_(stiffness) {}

  InternalForce::InternalForce(const LatticeStiffness &stiffness, Features features)
    : stiffness_(stiffness), features_(features)
  {}

  InternalForce::Kernel InternalForce::select_kernel() const
  {
    // The table codes (which cell terms exist) can change when bonds break, so the kernel is
    // chosen per call; the choice is a few comparisons.
    switch (features_.plasticity)
      {
      case PlasticityModel::j2:
        if (!features_.fracture && !features_.reference_kernel && stiffness_.model() != StiffnessModel::classic &&
            !stiffness_.has_cell_tangential())
          return stiffness_.has_cell_volumetric() ? &j2_row_kernel<true> : &j2_row_kernel<false>;
        return kernel_for<Plastic::j2>(stiffness_, features_.fracture);
      case PlasticityModel::spring: return kernel_for<Plastic::spring>(stiffness_, features_.fracture);
      default:
        if (!features_.fracture && !features_.reference_kernel)
          return elastic_row_kernel_for(stiffness_);
        return kernel_for<Plastic::none>(stiffness_, features_.fracture);
      }
  }

  bool InternalForce::uses_row_kernel() const
  {
    const Kernel k = select_kernel();
    for (Kernel row : {elastic_row_kernel_for(stiffness_), Kernel(&j2_row_kernel<true>), Kernel(&j2_row_kernel<false>)})
      if (k == row)
        return true;
    return false;
  }

  double InternalForce::compute(const VectorField &u, VectorField &f) const
  {
    if (has_features())
      throw std::logic_error("InternalForce::compute without a context on a lattice with plasticity or fracture");
    return select_kernel()(stiffness_, u, f, nullptr);
  }

  double InternalForce::compute(const VectorField &u, VectorField &f, Context &context) const
  {
    return select_kernel()(stiffness_, u, f, &context);
  }

  std::array<double, 3> InternalForce::bond_force(const VectorField &u, std::size_t s, int d, const Context *ctx) const
  {
    const LatticeStiffness &k = stiffness_;
    const CubicLattice &lattice = k.lattice();
    if (!lattice.has_bond(s, d))
      return {{0, 0, 0}};
    const auto geometry = bond_geometry(lattice.spacing());
    const std::size_t j = s + lattice.offset(d);
    const double du[3] = {u.x[j] - u.x[s], u.y[j] - u.y[s], u.z[j] - u.z[s]};
    double fb[3], offset[3] = {0, 0, 0}, work = 0, stretch = 0, trial = 0;
    const bool classic = k.model() == StiffnessModel::classic;
    const double kn = k.normal(s, d), ks = k.tangential(s, d);
    if (features_.plasticity == PlasticityModel::j2 && ctx && ctx->trial)
      {
        const double *p = ctx->trial->plastic_strain.data();
        plastic_offset(p + 6 * s, p + 6 * j, geometry[d].offset, offset);
        classic ? bond_law<true, Plastic::j2>(geometry[d], kn, ks, du, fb, offset, 0, nullptr, 0, work, stretch)
                : bond_law<false, Plastic::j2>(geometry[d], kn, ks, du, fb, offset, 0, nullptr, 0, work, stretch);
      }
    else if (features_.plasticity == PlasticityModel::spring && ctx && ctx->committed)
      {
        // The force of the current (trial) state: start from the trial elongation if present.
        const LatticeState *state = ctx->trial && !ctx->trial->bond_plastic_elongation.empty() ? ctx->trial : ctx->committed;
        const double p = state->bond_plastic_elongation[nd * s + d];
        classic ? bond_law<true, Plastic::spring>(geometry[d], kn, ks, du, fb, offset, p, &trial, ctx->spring_yield_strain,
                                                   work, stretch)
                : bond_law<false, Plastic::spring>(geometry[d], kn, ks, du, fb, offset, p, &trial,
                                                    ctx->spring_yield_strain, work, stretch);
      }
    else
      classic ? bond_law<true, Plastic::none>(geometry[d], kn, ks, du, fb, offset, 0, nullptr, 0, work, stretch)
              : bond_law<false, Plastic::none>(geometry[d], kn, ks, du, fb, offset, 0, nullptr, 0, work, stretch);
    return {{fb[0], fb[1], fb[2]}};
  }

  void InternalForce::sphere_stress(const VectorField &u, const std::vector<double> &volume,
                                    std::vector<double> &stress, const Context *ctx) const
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
          const std::array<double, 3> fb = bond_force(u, s, d, ctx);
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
        const bool j2 = features_.plasticity == PlasticityModel::j2 && ctx && ctx->trial;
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
              {
                double mean[6] = {0, 0, 0, 0, 0, 0};
                if (j2)
                  for (int a = 0; a < 8; ++a)
                    for (int q = 0; q < 6; ++q)
                      mean[q] += ctx->trial->plastic_strain[6 * corners[a] + q] / 8.0;
                CellTerms::add_tangential(G, k.cell_tangential(c), P, j2 ? mean : nullptr);
              }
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
