#include "apps/report/LoadPeaks.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dsemfem
{
  LoadPeaks::LoadPeaks(const std::vector<double> &time, const std::vector<double> &displacement,
                       const std::vector<double> &load)
    : time_(time), displacement_(displacement), load_(load)
  {
    if (time.size() != displacement.size() || time.size() != load.size())
      throw std::invalid_argument("LoadPeaks: time, displacement and load differ in length");
    for (std::size_t i = 1; i < time.size(); ++i)
      if (!(time[i] > time[i - 1]))
        throw std::invalid_argument("LoadPeaks: the times do not increase");
  }

  std::vector<double> LoadPeaks::smoothed(double window) const
  {
    const std::size_t n = load_.size();
    if (!(window > 0) || n == 0)
      return load_;
    // The sample mean over the window (history rows are equally spaced in steps, so in time).
    std::vector<double> prefix(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      prefix[i + 1] = prefix[i] + load_[i];
    std::vector<double> out(n);
    std::size_t first = 0, last = 0; // [first, last) is the window of row i
    for (std::size_t i = 0; i < n; ++i)
      {
        while (time_[first] < time_[i] - 0.5 * window)
          ++first;
        last = std::max(last, i + 1);
        while (last < n && time_[last] <= time_[i] + 0.5 * window)
          ++last;
        out[i] = (prefix[last] - prefix[first]) / double(last - first);
      }
    return out;
  }

  std::vector<LoadPeaks::Peak> LoadPeaks::find(double window, double drop) const
  {
    if (!(drop > 0))
      throw std::invalid_argument("LoadPeaks: the drop threshold must be positive");
    const std::vector<double> p = smoothed(window);
    std::vector<Peak> peaks;
    if (p.empty())
      return peaks;
    bool rising = true; // looking for a maximum
    std::size_t extreme = 0;
    double minimum = p[0];
    bool armed = false; // the load has risen by `drop` above the last minimum
    for (std::size_t i = 1; i < p.size(); ++i)
      {
        if (rising)
          {
            // Until the rise is armed the candidate maximum comes after the lowest load so far: a
            // history that starts high (the impact spike of a platen set moving at once) and dips
            // has its first peak on the rise after the dip, not at its start.
            if (!armed && p[i] < minimum)
              minimum = p[i], extreme = i;
            if (p[i] > p[extreme])
              extreme = i;
            if (p[i] >= minimum + drop)
              armed = true;
            if (armed && p[i] <= p[extreme] - drop)
              {
                Peak peak;
                peak.index = extreme;
                peak.time = time_[extreme];
                peak.displacement = displacement_[extreme];
                peak.load = p[extreme];
                peak.raw_load = largest_around(load_, peak, window);
                peaks.push_back(peak);
                rising = false, armed = false;
                extreme = i, minimum = p[i];
              }
          }
        else
          {
            if (p[i] < minimum)
              minimum = p[i], extreme = i;
            if (p[i] >= minimum + drop)
              rising = true, armed = true, extreme = i;
          }
      }
    return peaks;
  }

  double LoadPeaks::largest_around(const std::vector<double> &column, const Peak &peak, double window) const
  {
    if (column.size() != time_.size() || peak.index >= column.size())
      throw std::invalid_argument("LoadPeaks: a column of another length than the history");
    double largest = column[peak.index];
    for (std::size_t j = 0; j < column.size(); ++j)
      if (std::abs(time_[j] - peak.time) <= 0.5 * window)
        largest = std::max(largest, column[j]);
    return largest;
  }

  bool LoadPeaks::decreasing(const std::vector<Peak> &peaks)
  {
    for (std::size_t k = 1; k < peaks.size(); ++k)
      if (!(peaks[k].load < peaks[k - 1].load))
        return false;
    return true;
  }
} // namespace dsemfem
