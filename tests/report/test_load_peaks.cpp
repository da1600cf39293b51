// LoadPeaks: smoothing and hysteresis peak finding of a load history (the dynamic buckling
// report's peaks), on synthetic histories whose peaks are known.
#include "apps/report/LoadPeaks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace
{
  constexpr double pi = 3.14159265358979323846;

  // Decaying peaks at t = 0.25 + k (k = 0 ... 9) with a ringing of period 0.02 on top.
  struct Signal
  {
    std::vector<double> t, u, p;
    explicit Signal(double ringing)
    {
      for (int i = 0; i <= 10000; ++i)
        {
          const double time = 1e-3 * i;
          t.push_back(time);
          u.push_back(2 * time);
          p.push_back(10 * std::exp(-0.2 * time) * (1 + std::sin(2 * pi * (time))) / 2 +
                      ringing * std::sin(2 * pi * time / 0.02));
        }
    }
  };
} // namespace

TEST(LoadPeaks, SmoothingRemovesTheRingingAndFindsEveryDecayingPeak)
{
  const Signal s(0.8);
  const dsemfem::LoadPeaks finder(s.t, s.u, s.p);
  // Without smoothing the ringing (amplitude 0.8 > drop 0.5) makes spurious peaks.
  EXPECT_GT(finder.find(0.0, 0.5).size(), 100u);
  const auto peaks = finder.find(0.02, 0.5);
  ASSERT_EQ(peaks.size(), 10u);
  const Signal clean(0.0);
  for (std::size_t k = 0; k < peaks.size(); ++k)
    {
      // The maximum of the signal without ringing near t = 0.25 + k (the decay moves it earlier).
      std::size_t best = clean.t.size();
      for (std::size_t i = 0; i < clean.t.size(); ++i)
        if (std::abs(clean.t[i] - (0.25 + k)) < 0.1 && (best == clean.t.size() || clean.p[i] > clean.p[best]))
          best = i;
      EXPECT_NEAR(peaks[k].time, clean.t[best], 0.01) << k;
      EXPECT_DOUBLE_EQ(peaks[k].displacement, 2 * peaks[k].time);
      // The 21 samples of the window leave 1/21 of the ringing: the smoothed peak is the clean
      // one within 0.8/21; the raw maximum has the ringing on top.
      EXPECT_NEAR(peaks[k].load, clean.p[best], 0.8 / 21 + 1e-3) << k;
      EXPECT_GT(peaks[k].raw_load, peaks[k].load + 0.7) << k;
    }
  EXPECT_TRUE(dsemfem::LoadPeaks::decreasing(peaks));
}

TEST(LoadPeaks, WigglesSmallerThanTheDropAreNoPeaksAndARisingPeakIsNotDecreasing)
{
  // A rise to 10, a wiggle of 0.3 at the top, a fall to 2, a higher second peak of 12, a fall.
  std::vector<double> t, p;
  const std::vector<double> knots{0, 10, 9.7, 10, 2, 12, 1};
  for (std::size_t k = 0; k + 1 < knots.size(); ++k)
    for (int i = 0; i < 100; ++i)
      {
        t.push_back(k + 0.01 * i);
        p.push_back(knots[k] + (knots[k + 1] - knots[k]) * 0.01 * i);
      }
  const dsemfem::LoadPeaks finder(t, t, p);
  const auto peaks = finder.find(0.0, 1.0);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_NEAR(peaks[0].load, 10.0, 1e-9);
  EXPECT_NEAR(peaks[0].time, 1.0, 1e-9); // the first of the two equal maxima
  EXPECT_NEAR(peaks[1].load, 12.0, 1e-9);
  EXPECT_NEAR(peaks[1].time, 5.0, 1e-9);
  EXPECT_FALSE(dsemfem::LoadPeaks::decreasing(peaks));
  // A history that ends while still rising has no peak there.
  const std::vector<double> rise_t{0, 1, 2}, rise_p{0, 5, 10};
  EXPECT_TRUE(dsemfem::LoadPeaks(rise_t, rise_t, rise_p).find(0.0, 1.0).empty());
}

TEST(LoadPeaks, AHistoryStartingHighHasItsPeaksAfterTheFirstDip)
{
  // An impact spike: the load starts at 12, falls to 2, rises to 10 (below the start), falls to
  // 1, rises to 6 and falls to 0. The start is no peak; the two rises after dips are.
  std::vector<double> t, p;
  const std::vector<double> knots{12, 2, 10, 1, 6, 0};
  for (std::size_t k = 0; k + 1 < knots.size(); ++k)
    for (int i = 0; i < 100; ++i)
      {
        t.push_back(k + 0.01 * i);
        p.push_back(knots[k] + (knots[k + 1] - knots[k]) * 0.01 * i);
      }
  const auto peaks = dsemfem::LoadPeaks(t, t, p).find(0.0, 1.2);
  ASSERT_EQ(peaks.size(), 2u);
  EXPECT_NEAR(peaks[0].time, 2.0, 1e-9);
  EXPECT_NEAR(peaks[0].load, 10.0, 1e-9);
  EXPECT_NEAR(peaks[1].time, 4.0, 1e-9);
  EXPECT_NEAR(peaks[1].load, 6.0, 1e-9);
  EXPECT_TRUE(dsemfem::LoadPeaks::decreasing(peaks));
}

TEST(LoadPeaks, RefusesMismatchedOrUnorderedHistories)
{
  EXPECT_THROW(dsemfem::LoadPeaks({0, 1}, {0, 1}, {0}), std::invalid_argument);
  EXPECT_THROW(dsemfem::LoadPeaks({0, 1, 1}, {0, 1, 2}, {0, 1, 2}), std::invalid_argument);
  const dsemfem::LoadPeaks finder({0, 1}, {0, 1}, {0, 1});
  EXPECT_THROW(finder.find(0.0, 0.0), std::invalid_argument);
}

TEST(LoadPeaks, ContactAroundAPeakIsTheLargestWithinItsWindow)
{
  // The ten decaying peaks (near t = 0.24 + k); a contact count that is 0 before t = 5 and the
  // row's index from there on (rising, so the window's last row holds the largest).
  const Signal s(0.0);
  std::vector<double> pairs(s.t.size());
  for (std::size_t i = 0; i < s.t.size(); ++i)
    pairs[i] = s.t[i] >= 5.0 ? double(i) : 0.0;
  const dsemfem::LoadPeaks finder(s.t, s.u, s.p);
  const double window = 0.0205; // 10 rows of 1e-3 on either side of a peak
  const auto peaks = finder.find(window, 0.5);
  ASSERT_EQ(peaks.size(), 10u);
  int with_contact = 0;
  for (std::size_t k = 0; k < peaks.size(); ++k)
    {
      const double around = finder.largest_around(pairs, peaks[k], window);
      if (peaks[k].time < 5.0)
        EXPECT_EQ(around, 0.0) << k;
      else
        EXPECT_EQ(around, double(peaks[k].index + 10)) << k;
      with_contact += around > 0;
    }
  EXPECT_EQ(with_contact, 5);
  // A count that falls: the window's first row holds the largest.
  std::vector<double> falling(s.t.size());
  for (std::size_t i = 0; i < s.t.size(); ++i)
    falling[i] = double(s.t.size() - i);
  EXPECT_EQ(finder.largest_around(falling, peaks[3], window), double(s.t.size() - (peaks[3].index - 10)));
  EXPECT_THROW(finder.largest_around({1.0, 2.0}, peaks[0], window), std::invalid_argument);
}
