// What a run writes besides its summary.
#pragma once

#include "dsem/model/Region.h"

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
  };
} // namespace dsem
