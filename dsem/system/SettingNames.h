// The scene words of the DSEM settings' enumerations, for run logs and summaries.
#pragma once

#include "dsem/bonds/BoundaryRule.h"
#include "dsem/calibration/StiffnessModel.h"
#include "dsem/lattice/GeometryConvention.h"

namespace dsem
{
  inline const char *name_of(StiffnessModel m) { return m == StiffnessModel::classic ? "classic" : "objective"; }
  inline const char *name_of(BoundaryRule r)
  {
    switch (r)
      {
      case BoundaryRule::uniform: return "uniform";
      case BoundaryRule::seed: return "seed";
      case BoundaryRule::calibrated: return "calibrated";
      default: return "cell";
      }
  }
  inline const char *name_of(GeometryConvention c) { return c == GeometryConvention::centres ? "centres" : "filled"; }
} // namespace dsem
