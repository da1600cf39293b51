#include "dsem/io/LatticeProbe.h"

#include "dsem/bonds/CellTerms.h"

#include <algorithm>
#include <cmath>

namespace dsem
{
  LatticeProbe::LatticeProbe(const DsemSystem &system) : system_(system) {}

  std::vector<std::array<double, 3>> LatticeProbe::displacement_at(const VectorField &u,
                                                                    const std::vector<Point> &points) const
  {
    const CubicLattice &lat = system_.lattice();
    const auto &n = lat.n();
    const double L = lat.spacing();
    std::vector<std::array<double, 3>> out;
    out.reserve(points.size());
    for (const Point &p : points)
      {
        int base[3];
        double w[3];
        for (int d = 0; d < 3; ++d)
          {
            const double g = std::clamp((p[d] - lat.first_centre()[d]) / L, 0.0, double(n[d] - 1));
            base[d] = std::min(static_cast<int>(std::floor(g)), n[d] - 2);
            w[d] = g - base[d];
          }
        std::array<double, 3> value{{0, 0, 0}};
        for (int a = 0; a < 8; ++a)
          {
            const int di = a & 1, dj = (a >> 1) & 1, dk = (a >> 2) & 1;
            const double weight = (di ? w[0] : 1 - w[0]) * (dj ? w[1] : 1 - w[1]) * (dk ? w[2] : 1 - w[2]);
            if (weight == 0.0)
              continue;
            const std::size_t s = lat.index(base[0] + di, base[1] + dj, base[2] + dk);
            value[0] += weight * u.x[s], value[1] += weight * u.y[s], value[2] += weight * u.z[s];
          }
        out.push_back(value);
      }
    return out;
  }

  LatticeProbe::SectionForce LatticeProbe::section_force(const VectorField &u, const LatticeState &state, int axis,
                                                         double position, int along) const
  {
    const CubicLattice &lat = system_.lattice();
    const double L = lat.spacing();
    const auto &n = lat.n();
    // The cut lies between layers `lower` and `lower + 1` along `axis`.
    const int lower = std::clamp(static_cast<int>(std::floor((position - lat.first_centre()[axis]) / L)), 0, n[axis] - 2);
    SectionForce result;
    result.position = lat.first_centre()[axis] + (lower + 0.5) * L;
    result.coordinate.resize(n[along]);
    for (int i = 0; i < n[along]; ++i)
      result.coordinate[i] = lat.first_centre()[along] + i * L;
    result.distribution.assign(n[along], {{0, 0, 0}});
    auto add = [&](std::size_t upper_sphere, const double f[3], double share) {
      const int line = lat.grid_index(upper_sphere)[along];
      for (int c = 0; c < 3; ++c)
        {
          result.distribution[line][c] += share * f[c];
          result.total[c] += share * f[c];
        }
    };
    LatticeState scratch = state;
    const InternalForce::Context context = system_.context(state, scratch, nullptr);
    // Bonds across the cut: the force of the lower sphere on the upper one.
    for (std::size_t s = 0; s < lat.n_spheres(); ++s)
      {
        const auto g = lat.grid_index(s);
        for (int d = 0; d < CubicLattice::n_directions; ++d)
          {
            const int step = CubicLattice::directions()[d][axis];
            if (!lat.has_bond(s, d) || step == 0)
              continue;
            const int other = g[axis] + step;
            const bool crosses = (g[axis] == lower && other == lower + 1) || (g[axis] == lower + 1 && other == lower);
            if (!crosses)
              continue;
            const std::array<double, 3> fb = system_.internal_force().bond_force(u, s, d, &context); // on s
            const std::size_t j = s + lat.offset(d);
            if (g[axis] == lower)
              {
                const double on_upper[3] = {-fb[0], -fb[1], -fb[2]};
                add(j, on_upper, 1.0);
              }
            else
              add(s, fb.data(), 1.0);
          }
      }
    // Cells straddling the cut: the forces they put on their upper corners.
    const LatticeStiffness &k = system_.stiffness();
    if (k.model() == StiffnessModel::objective && (k.has_cell_volumetric() || k.has_cell_tangential()))
      {
        const double inv_4L = 0.25 / L;
        for (std::size_t c = 0; c < lat.n_spheres(); ++c)
          {
            if (!k.cell_codes()[c] || lat.grid_index(c)[axis] != lower)
              continue;
            const auto corners = lat.cell_spheres(c);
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
                const bool j2 = !state.plastic_strain.empty();
                if (j2)
                  for (int a = 0; a < 8; ++a)
                    for (int q = 0; q < 6; ++q)
                      mean[q] += state.plastic_strain[6 * corners[a] + q] / 8.0;
                CellTerms::add_tangential(G, k.cell_tangential(c), P, j2 ? mean : nullptr);
              }
            for (int a = 0; a < 8; ++a)
              {
                if (CellTerms::sign(a, axis) < 0)
                  continue; // lower corner
                double f[3];
                for (int i = 0; i < 3; ++i)
                  f[i] = -(P[i][0] * CellTerms::sign(a, 0) + P[i][1] * CellTerms::sign(a, 1) +
                           P[i][2] * CellTerms::sign(a, 2)) * inv_4L;
                // The upper corners' cell forces sum to the force the cell transmits upwards
                // (the lower corners carry the opposite).
                add(corners[a], f, 1.0);
              }
          }
      }
    return result;
  }

  std::vector<double> LatticeProbe::plastic_columns(const LatticeState &state, int axis) const
  {
    const CubicLattice &lat = system_.lattice();
    const auto &n = lat.n();
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const int first = std::min(a, b), second = std::max(a, b);
    std::vector<double> column(static_cast<std::size_t>(n[first]) * n[second], 0.0);
    const double L = lat.spacing();
    for (std::size_t s = 0; s < lat.n_spheres(); ++s)
      {
        double value = 0;
        if (!state.equivalent_plastic_strain.empty())
          value = state.equivalent_plastic_strain[s];
        if (!state.bond_plastic_elongation.empty())
          for (int d = 0; d < CubicLattice::n_directions; ++d)
            if (lat.has_bond(s, d))
              value = std::max(value, std::abs(state.bond_plastic_elongation[CubicLattice::n_directions * s + d]) /
                                        (CubicLattice::is_diagonal(d) ? std::sqrt(2.0) * L : L));
        const auto g = lat.grid_index(s);
        double &c = column[static_cast<std::size_t>(g[first]) + n[first] * g[second]];
        c = std::max(c, value);
      }
    return column;
  }
} // namespace dsem
