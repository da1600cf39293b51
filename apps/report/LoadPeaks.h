// The load peaks of a load history (progressive buckling): the history is smoothed by a centred
// moving average over a time window (the platen reaction rings with the stress waves running
// along the specimen; a window of a few wave transits removes them), then the peaks are found
// with a hysteresis threshold: a maximum counts once the load has fallen by `drop` below it
// after it and had risen by `drop` above the previous minimum before it.
#pragma once

#include <cstddef>
#include <vector>

namespace dsemfem
{
  class LoadPeaks
  {
  public:
    struct Peak
    {
      std::size_t index = 0;  // row of the history
      double time = 0;
      double displacement = 0; // loading-end displacement at the peak
      double load = 0;         // smoothed load at the peak
      double raw_load = 0;     // largest unsmoothed load within the window around it
    };

    // time must increase; the three vectors have the same length. Throws std::invalid_argument.
    LoadPeaks(const std::vector<double> &time, const std::vector<double> &displacement,
              const std::vector<double> &load);

    // Centred moving average of the load over [t - window/2, t + window/2]; window 0 keeps it.
    std::vector<double> smoothed(double window) const;

    // Peaks of the smoothed load in time order. drop > 0 [load units].
    std::vector<Peak> find(double window, double drop) const;

    // The largest value of `column` (one per history row) over the rows within window/2 of the
    // peak's time, its own row included: e.g. the contact pairs or overlap while a peak is carried.
    double largest_around(const std::vector<double> &column, const Peak &peak, double window) const;

    // Whether every peak after the first is lower than the one before it.
    static bool decreasing(const std::vector<Peak> &peaks);

  private:
    std::vector<double> time_, displacement_, load_;
  };
} // namespace dsemfem
