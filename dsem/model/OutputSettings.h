// What a run writes besides its summary.
#pragma once

#include "dsem/model/Region.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace dsem
{
  struct NamedRegion
  {
    std::string name;
    Region region;
  };

  struct OutputSettings
  {
    std::size_t n_field_outputs = 20;    // XDMF snapshots over the run (plus the final state)
    std::size_t n_history_outputs = 200; // CSV rows over the run (plus the final state)
    std::vector<NamedRegion> probes;     // mean displacement of each region -> history.csv
    std::vector<NamedRegion> reactions;  // total reaction force on each region -> history.csv
    bool write_fields = true;
    // Checkpoints kept in the run folder: checkpoint.h5 and the n - 1 before it (CheckpointRotation).
    std::size_t n_kept_checkpoints = 1;
    // Extra field snapshots (sorted): each at the first step that reaches it, so the deformed
    // shape at a chosen instant is in fields.xdmf whatever the step count.
    std::vector<double> field_times;

    // Whether a step from t_before to t_after reaches one of the field times: one in
    // (t_before + tol, t_after + tol]. Times summed step by step drift from k dt by ~k eps, so a
    // field time on an evenly spaced output step can fall a little after that step's time; the
    // same tolerance at both ends counts it for that step and not again for the next (without
    // it, the step after wrote a second snapshot). tol = 1e-9 t allows ~1e7 steps of drift.
    bool reaches_field_time(double t_before, double t_after) const
    {
      const auto next = std::upper_bound(field_times.begin(), field_times.end(), t_before + field_time_tolerance(t_before));
      return next != field_times.end() && *next <= t_after + field_time_tolerance(t_after);
    }
    static double field_time_tolerance(double t) { return 1e-9 * std::abs(t); }

    // Whether step k of n is one of `outputs` evenly spaced output steps (the last always is).
    static bool is_output_step(std::size_t k, std::size_t n, std::size_t outputs)
    {
      return k == n || (k * outputs) / n != ((k - 1) * outputs) / n;
    }

    // FEM and hybrid runs: fields at step k of n (from t_before to t_after), evenly spaced or
    // reaching a field time.
    bool is_field_step(std::size_t k, std::size_t n, double t_before, double t_after) const
    {
      return is_output_step(k, n, n_field_outputs) || reaches_field_time(t_before, t_after);
    }
  };
} // namespace dsem
