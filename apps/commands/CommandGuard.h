// Runs a command and turns every way it can end into the exit-code convention: bad input -> 2
// with the message, failed run -> 3, anything unexpected -> 1.
#pragma once

#include <functional>
#include <string>

namespace dsemfem
{
  class CommandGuard
  {
  public:
    static int run(const std::string &program, const std::function<int()> &command);
  };
} // namespace dsemfem
