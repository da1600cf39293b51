// A kinematic boundary condition on a region: fixed components, or components whose
// displacement or velocity follows a function of time.
#pragma once

#include "dsem/model/Region.h"
#include "dsem/model/TimeFunction.h"

#include <array>

namespace dsem
{
  struct Constraint
  {
    enum class Type
    {
      fixed,
      displacement,
      velocity
    };

    Region region;
    Type type = Type::fixed;
    std::array<bool, 3> components{{false, false, false}};
    std::array<TimeFunction, 3> value; // for displacement / velocity, per constrained component
  };
} // namespace dsem
