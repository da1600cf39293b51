#include "apps/report/PlateBendingBenchmark.h"
#include "dsem/base/NumberText.h"

#include "dsem/base/InputError.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dsemfem
{
  namespace
  {
    std::string text(double v) { return dsem::number_text(v, 6); }
  } // namespace

  PlateBendingBenchmark::PlateBendingBenchmark(const dsem::Model &model, const std::vector<double> &pressures)
    : pressure_(nullptr)
    , origin_(model.geometry.origin)
    , size_(model.geometry.size)
    , end_time_(model.analysis.end_time)
    , n_steps_(model.analysis.n_load_steps)
  {
    if (model.analysis.type != dsem::Analysis::Type::static_solve)
      throw dsem::InputError("Analysis/type", "dynamic", "static (the plate-bending report compares static states)");
    if (!(size_[2] < size_[0] && size_[2] < size_[1]))
      throw dsem::InputError("Geometry/size", text(size_[0]) + ", " + text(size_[1]) + ", " + text(size_[2]),
                             "a plate: the z size smaller than the x and y sizes");
    for (const auto &p : model.loads.pressures)
      if (p.face.kind == dsem::Region::Kind::face && p.face.axis == 2 && p.face.side == 1)
        pressure_ = &p.value;
    if (!pressure_ || model.loads.pressures.size() != 1 || !model.loads.forces.empty())
      throw dsem::InputError("Loads/pressure", model.loads.pressures.empty() ? "(none)" : "(as given)",
                             "exactly one load: a pressure on the top face z+ (and no region forces)");
    if (pressures.empty())
      throw dsem::InputError("--loads", "(empty)", "at least one comparison pressure");
    pressures_ = pressures;
    std::sort(pressures_.begin(), pressures_.end());
    std::string reached;
    for (std::size_t k = 1; k <= n_steps_; ++k)
      reached += (k > 1 ? ", " : "") + text(pressure_at(step_time(k)) / 1e6);
    for (const double p : pressures_)
      {
        std::size_t found = 0;
        for (std::size_t k = 1; k <= n_steps_ && !found; ++k)
          if (std::abs(pressure_at(step_time(k)) - p) <= 1e-9 * std::abs(p))
            found = k;
        if (!found)
          throw dsem::InputError("--loads", text(p / 1e6) + " MPa",
                                 "pressures reached at the scene's load steps [MPa]: " + reached);
        compare_steps_.push_back(found);
      }
  }

  double PlateBendingBenchmark::pressure_at(double time) const { return (*pressure_)(time); }

  int PlateBendingBenchmark::compare_index(std::size_t k) const
  {
    const auto it = std::find(compare_steps_.begin(), compare_steps_.end(), k);
    return it == compare_steps_.end() ? -1 : int(it - compare_steps_.begin());
  }

  std::vector<PlateBendingBenchmark::Point> PlateBendingBenchmark::line_points(unsigned int line, unsigned int n,
                                                                               double z) const
  {
    std::vector<Point> points;
    for (unsigned int i = 0; i < n; ++i)
      {
        const double s = n > 1 ? double(i) / (n - 1) : 0.5;
        if (line == 0)
          points.push_back({{origin_[0] + s * size_[0], line_I_y(), z}});
        else
          points.push_back({{line_II_x(), origin_[1] + s * size_[1], z}});
      }
    return points;
  }
} // namespace dsemfem
