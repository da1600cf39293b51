// The plate-bending benchmark as read from a scene (docs/validation.md): a plate (box thin in z)
// under a pressure on its top face, loaded in the scene's static load steps, compared at chosen
// pressures on line I (y = a/2), line II (x = a/4), the section x = a/4, the supports and the
// plastic zone. Checks that the scene is such a problem and that every comparison pressure is
// reached at a load step (dsem::InputError otherwise).
#pragma once

#include "apps/report/PlateMeasurement.h"
#include "dsem/io/ProgressLine.h"
#include "dsem/io/RunFolder.h"
#include "dsem/model/Model.h"

#include <chrono>
#include <cstddef>
#include <sstream>
#include <string>
#include <vector>

namespace dsemfem
{
  class PlateBendingBenchmark
  {
  public:
    using Point = PlateMeasurement::Point;

    // pressures: the comparison loads [Pa].
    PlateBendingBenchmark(const dsem::Model &model, const std::vector<double> &pressures);

    double length_x() const { return size_[0]; }
    double length_y() const { return size_[1]; }
    double thickness() const { return size_[2]; }
    const std::array<double, 3> &origin() const { return origin_; }
    double line_I_y() const { return origin_[1] + 0.5 * size_[1]; }
    double line_II_x() const { return origin_[0] + 0.25 * size_[0]; }
    double section_x() const { return line_II_x(); }
    double top_z() const { return origin_[2] + size_[2]; }

    std::size_t n_load_steps() const { return n_steps_; }
    double step_time(std::size_t k) const { return end_time_ * double(k) / double(n_steps_); }
    double pressure_at(double time) const;
    // Comparison loads in increasing order and the load steps (1 ... n) that reach them.
    const std::vector<double> &pressures() const { return pressures_; }
    const std::vector<std::size_t> &compare_steps() const { return compare_steps_; }
    // Index into pressures() of load step k, or -1.
    int compare_index(std::size_t k) const;

    // n evenly spaced points on line I or II at height z.
    std::vector<Point> line_points(unsigned int line, unsigned int n, double z) const;

    // The load sequence of one method: step(t) solves load step t and returns its Newton
    // iterations; after each comparison step measure(t) records a measurement and returns it, and
    // a line "label: p = ..., Q(a/4) = ..., max plastic strain ..." goes to the folder's log.
    // Progress on the terminal. solve_seconds: the wall time without measuring (set also when a
    // step throws); iterations: the sum over the steps.
    template <class Step, class Measure>
    void run_load_steps(dsem::RunFolder &folder, const std::string &label, Step &&step, Measure &&measure,
                        double &solve_seconds, unsigned int &iterations) const
    {
      using Clock = std::chrono::steady_clock;
      const auto since = [](Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); };
      dsem::ProgressLine progress(label, step_time(n_steps_));
      const auto start = Clock::now();
      double measuring = 0;
      try
        {
          for (std::size_t k = 1; k <= n_steps_; ++k)
            {
              const double t = step_time(k);
              const unsigned int n_iterations = step(t);
              iterations += n_iterations;
              progress.update(k, t, "Newton " + std::to_string(n_iterations) + " it");
              if (compare_index(k) < 0)
                continue;
              const auto measure_start = Clock::now();
              const PlateMeasurement &m = measure(t);
              measuring += since(measure_start);
              std::ostringstream text;
              text.precision(4);
              text << label << ": p = " << m.pressure / 1e6 << " MPa, Q(a/4) = " << m.section_shear
                   << " N, max plastic strain " << m.max_plastic_strain;
              folder.message(text.str());
            }
        }
      catch (...)
        {
          solve_seconds = since(start) - measuring;
          throw;
        }
      progress.finish(n_steps_, step_time(n_steps_));
      solve_seconds = since(start) - measuring;
    }

  private:
    const dsem::TimeFunction *pressure_;
    std::array<double, 3> origin_, size_;
    double end_time_;
    std::size_t n_steps_;
    std::vector<double> pressures_;
    std::vector<std::size_t> compare_steps_;
  };
} // namespace dsemfem
