#include "dsem/calibration/SeedClassCalibration.h"

#include "dsem/bonds/CellTerms.h"
#include "dsem/bonds/LatticeStiffness.h"
#include "dsem/lattice/CubicLattice.h"

#include <cmath>

namespace dsem
{
  std::array<double, 4> SeedClassCalibration::class_factors(const SpringConstants &k, StiffnessModel model, double L,
                                                            double E, double nu, GeometryConvention convention)
  {
    // A 3x3x3 block holds one sphere of every class: centre, face centres, edge centres, corners.
    CubicLattice lattice({{3, 3, 3}}, L, {{0, 0, 0}}, convention);
    lattice.create_bonds();
    const LatticeStiffness stiffness(lattice, k, model, BoundaryRule::uniform);
    const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
    const std::array<std::size_t, 4> representative{
      {lattice.index(1, 1, 1), lattice.index(1, 1, 0), lattice.index(1, 0, 0), lattice.index(0, 0, 0)}};

    std::array<double, 4> lattice_energy{}, continuum_energy{};
    for (int mode = 0; mode < 6; ++mode)
      {
        double eps[3][3] = {};
        if (mode < 3)
          eps[mode][mode] = 1;
        else
          {
            const int i = mode == 3 ? 1 : 0, j = mode == 5 ? 1 : 2;
            eps[i][j] = eps[j][i] = 0.5; // engineering shear strain 1
          }
        double trace = eps[0][0] + eps[1][1] + eps[2][2], contraction = 0;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            contraction += eps[i][j] * eps[i][j];
        const double W = 0.5 * lambda * trace * trace + mu * contraction;

        // Linearised energy of a bond and of a cell under the uniform strain.
        auto bond_energy = [&](std::size_t s, int d) {
          const auto &e = CubicLattice::directions()[d];
          const double len = L * std::sqrt(double(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
          double X[3] = {L * e[0], L * e[1], L * e[2]}, du[3];
          for (int i = 0; i < 3; ++i)
            du[i] = eps[i][0] * X[0] + eps[i][1] * X[1] + eps[i][2] * X[2];
          const double dn = (du[0] * X[0] + du[1] * X[1] + du[2] * X[2]) / len;
          double energy = 0.5 * stiffness.normal(s, d) * dn * dn;
          const double ks = stiffness.tangential(s, d);
          if (ks != 0.0)
            {
              double t2 = 0;
              for (int i = 0; i < 3; ++i)
                t2 += std::pow(du[i] - dn * X[i] / len, 2);
              energy += 0.5 * ks * t2;
            }
          return energy;
        };
        auto cell_energy = [&](std::size_t c) {
          CellTerms::Matrix G{}, P{};
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
              G[i][j] = eps[i][j] * 1e-6; // small: the cell terms are then linear
          double energy = 0;
          if (stiffness.volumetric(c) != 0.0)
            energy += CellTerms::add_volumetric(G, stiffness.volumetric(c), P);
          if (stiffness.has_cell_tangential())
            energy += CellTerms::add_tangential(G, stiffness.cell_tangential(c), P);
          return energy / 1e-12;
        };

        for (int cls = 0; cls < 4; ++cls)
          {
            const std::size_t s = representative[cls];
            const auto g = lattice.grid_index(s);
            double energy = 0;
            for (int d = 0; d < CubicLattice::n_directions; ++d)
              {
                if (lattice.has_bond(s, d))
                  energy += 0.5 * bond_energy(s, d);
                const auto &e = CubicLattice::directions()[d];
                if (lattice.inside(g[0] - e[0], g[1] - e[1], g[2] - e[2]) && lattice.has_bond(s - lattice.offset(d), d))
                  energy += 0.5 * bond_energy(s - lattice.offset(d), d);
              }
            for (int a = 0; a < 2; ++a)
              for (int b = 0; b < 2; ++b)
                for (int c = 0; c < 2; ++c)
                  if (lattice.inside(g[0] - a, g[1] - b, g[2] - c) && lattice.geometric_cell(lattice.index(g[0] - a, g[1] - b, g[2] - c)))
                    energy += cell_energy(lattice.index(g[0] - a, g[1] - b, g[2] - c)) / 8.0;
            const double owned = convention == GeometryConvention::filled
                                   ? L * L * L
                                   : L * L * L * lattice.n_geometric_cells_around(s) / 8.0;
            lattice_energy[cls] += energy;
            continuum_energy[cls] += W * owned;
          }
      }
    std::array<double, 4> factors;
    for (int cls = 0; cls < 4; ++cls)
      factors[cls] = continuum_energy[cls] / lattice_energy[cls];
    return factors;
  }
} // namespace dsem
