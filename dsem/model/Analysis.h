// What kind of solution a scene asks for, over which (pseudo-)time.
#pragma once

#include <cstddef>

namespace dsem
{
  struct Analysis
  {
    enum class Type
    {
      static_solve, // equilibrium at each load step; t is a load parameter
      dynamic       // explicit time integration; t is physical time
    };

    Type type = Type::static_solve;
    double end_time = 1.0;
    std::size_t n_load_steps = 10;
    double time_step = 0.0;        // dynamic: 0 = automatic from the stability bound
    double time_step_safety = 0.9; // automatic step = safety * bound
  };
} // namespace dsem
