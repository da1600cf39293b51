#include "coupling/OverlapWeights.h"
#include "dsem/base/NumberText.h"

#include "dsem/base/InputError.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <sstream>

namespace coupling
{
  namespace
  {
    std::string text(double v) { return dsem::number_text(v, 10); }

    std::string triple(const std::array<double, 3> &v)
    {
      return "(" + text(v[0]) + ", " + text(v[1]) + ", " + text(v[2]) + ")";
    }

    // Whether v is a whole multiple of unit (relative round-off tolerance).
    bool is_multiple(double v, double unit)
    {
      const double q = v / unit;
      return std::abs(q - std::round(q)) < 1e-6 * std::max(1.0, std::abs(q));
    }
  } // namespace

  void OverlapWeights::check_region(const dsem::Geometry &body, const CouplingSettings &settings)
  {
    const auto upper = body.upper();
    const double tol = 1e-9 * std::min({body.size[0], body.size[1], body.size[2]});
    const std::string region = "Coupling/dsem region";
    const std::string &value = settings.dsem_region_text;
    const auto &lo = settings.dsem_lower;
    const auto &hi = settings.dsem_upper;
    for (int d = 0; d < 3; ++d)
      {
        if (!(hi[d] > lo[d]))
          throw dsem::InputError(region, value, "a box with positive extent in x, y and z");
        if (lo[d] < body.origin[d] - tol || hi[d] > upper[d] + tol)
          throw dsem::InputError(region, value,
                                 "a box inside the body " + triple(body.origin) + " - " + triple(upper));
      }
    if (!(settings.weight_floor >= 0 && settings.weight_floor < 0.5))
      throw dsem::InputError("Coupling/weight floor", text(settings.weight_floor),
                             "[0, 0.5) (the weights w_D and w_F = 1 - w_D must stay in [0, 1])");
  }

  OverlapWeights::OverlapWeights(const dsem::Geometry &body, const std::array<unsigned int, 3> &n_cells,
                                 const CouplingSettings &settings)
    : body_(body), n_(n_cells), settings_(settings)
  {
    const auto upper = body.upper();
    for (int d = 0; d < 3; ++d)
      h_[d] = body.size[d] / n_[d];
    tol_ = 1e-9 * std::min({h_[0], h_[1], h_[2]});
    check_region(body, settings);
    const std::string region = "Coupling/dsem region";
    const std::string &value = settings.dsem_region_text;
    const auto &lo = settings.dsem_lower;
    const auto &hi = settings.dsem_upper;
    for (int d = 0; d < 3; ++d)
      if (!is_multiple(lo[d] - body.origin[d], h_[d]) || !is_multiple(hi[d] - body.origin[d], h_[d]))
        throw dsem::InputError(region, value,
                               "a box whose faces lie on FE cell faces: coordinates origin + k h with h = " +
                                 triple(h_));
    bool any = false;
    for (int d = 0; d < 3; ++d)
      {
        banded_[2 * d] = lo[d] > body.origin[d] + tol_;
        banded_[2 * d + 1] = hi[d] < upper[d] - tol_;
        any |= banded_[2 * d] || banded_[2 * d + 1];
      }
    if (!any)
      throw dsem::InputError(region, value, "a box that leaves part of the body to the FEM (this one is the whole body)");

    const double w = settings.overlap_width;
    const std::string width = "Coupling/overlap width";
    for (int d = 0; d < 3; ++d)
      {
        const int n_bands = int(banded_[2 * d]) + int(banded_[2 * d + 1]);
        if (n_bands == 0)
          continue;
        if (w < h_[d] * (1 - 1e-9))
          throw dsem::InputError(width, text(w),
                                 "at least one FE cell across the band: [" + text(h_[d]) + ", ...) m along " +
                                   std::string(1, char('x' + d)));
        if (!is_multiple(w, h_[d]))
          throw dsem::InputError(width, text(w),
                                 "a whole number of FE cells along " + std::string(1, char('x' + d)) + " (h = " +
                                   text(h_[d]) + " m)");
        if (n_bands * w > hi[d] - lo[d] - h_[d] * (1 - 1e-9))
          throw dsem::InputError(width, text(w),
                                 "a band that leaves a DSEM core of at least one FE cell: at most " +
                                   text((hi[d] - lo[d] - h_[d]) / n_bands) + " m along " +
                                   std::string(1, char('x' + d)));
      }
  }

  void OverlapWeights::check_lattice_spacing(double spacing) const
  {
    for (int d = 0; d < 3; ++d)
      if (!is_multiple(h_[d], spacing))
        {
          std::ostringstream n;
          n << n_[0] << ", " << n_[1] << ", " << n_[2];
          throw dsem::InputError("FEM/subdivisions", n.str(),
                                 "FE cell sizes that are whole multiples of the DSEM lattice spacing L = " +
                                   text(spacing) + " (the cells are " + triple(h_) +
                                   "), so that lattice cubes never straddle two FE cells");
        }
  }

  double OverlapWeights::profile(double xi) const
  {
    xi = std::clamp(xi, 0.0, 1.0);
    return settings_.profile == CouplingSettings::Profile::linear ? xi : xi * xi * (3 - 2 * xi);
  }

  std::array<int, 3> OverlapWeights::cell_of(const std::array<double, 3> &x) const
  {
    std::array<int, 3> c;
    for (int d = 0; d < 3; ++d)
      c[d] = std::clamp(int(std::floor((x[d] - body_.origin[d]) / h_[d])), 0, int(n_[d]) - 1);
    return c;
  }

  double OverlapWeights::cell_weight(const std::array<int, 3> &c, Zone &zone) const
  {
    // Distance of the cell centre from the nearest banded face, inside the box.
    double distance = std::numeric_limits<double>::infinity();
    for (int d = 0; d < 3; ++d)
      {
        const double x = body_.origin[d] + (c[d] + 0.5) * h_[d];
        if (x < settings_.dsem_lower[d] || x > settings_.dsem_upper[d])
          {
            zone = Zone::fem;
            return 0.0;
          }
        if (banded_[2 * d])
          distance = std::min(distance, x - settings_.dsem_lower[d]);
        if (banded_[2 * d + 1])
          distance = std::min(distance, settings_.dsem_upper[d] - x);
      }
    const double xi = distance / settings_.overlap_width;
    if (xi > 1)
      {
        zone = Zone::core;
        return 1.0;
      }
    zone = Zone::overlap;
    const double f = settings_.weight_floor;
    return std::clamp(profile(xi), f, 1 - f);
  }

  double OverlapWeights::dsem_weight(const std::array<double, 3> &x) const
  {
    Zone z;
    return cell_weight(cell_of(x), z);
  }

  double OverlapWeights::fem_weight(const std::array<double, 3> &x) const
  {
    Zone z;
    const double w = cell_weight(cell_of(x), z);
    return z == Zone::fem ? 1.0 : (z == Zone::core ? 0.0 : 1.0 - w);
  }

  OverlapWeights::Zone OverlapWeights::zone(const std::array<double, 3> &x) const
  {
    Zone z;
    cell_weight(cell_of(x), z);
    return z;
  }
} // namespace coupling
