// Runs the dsemfem binary from tests: exit code and combined output.
#pragma once

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace dsemfem_test
{
  struct CommandResult
  {
    int exit_code;
    std::string output;
  };

  inline CommandResult run_dsemfem(const std::string &arguments)
  {
    const std::string command = std::string(DSEMFEM_BINARY) + " " + arguments + " 2>&1";
    FILE *pipe = popen(command.c_str(), "r");
    std::string output;
    std::array<char, 4096> buffer;
    while (pipe && fgets(buffer.data(), buffer.size(), pipe))
      output += buffer.data();
    const int status = pipe ? pclose(pipe) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
  }

  inline std::string scene_path(const std::string &name)
  {
    return std::string(DSEMFEM_SOURCE_DIR) + "/data/scenes/" + name;
  }
} // namespace dsemfem_test
