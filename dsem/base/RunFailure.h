// A run that cannot go on (instability, no convergence, singular system): carries a diagnosis
// (where, when, what to change). Programs map it to exit code 3; the run folder gets no summary.
#pragma once

#include <stdexcept>
#include <string>

namespace dsem
{
  class RunFailure : public std::runtime_error
  {
  public:
    explicit RunFailure(const std::string &diagnosis)
      : std::runtime_error(diagnosis)
    {}
  };
} // namespace dsem
