#include "apps/bench/FemBenchmark.h"

#include "dsem/base/Stopwatch.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

namespace dsemfem
{
  nlohmann::json FemBenchmark::run(unsigned int)
  {
    const std::filesystem::path program = std::filesystem::read_symlink("/proc/self/exe").parent_path() / "fem_benchmarks";
    if (!std::filesystem::exists(program))
      throw std::runtime_error("fem benchmark: " + program.string() + " not found (build the fem_benchmarks target)");
    const std::filesystem::path json =
      std::filesystem::temp_directory_path() / ("dsemfem_fem_bench_" + std::to_string(::getpid()) + ".json");
    const std::string command = "'" + program.string() + "' solvers explicit --json '" + json.string() + "'";
    const dsem::Stopwatch clock;
    std::cout << std::flush; // the benchmark's heading before the program's own lines
    std::fflush(stdout);
    const int status = std::system(command.c_str());
    if (status != 0)
      throw std::runtime_error("fem benchmark: '" + command + "' failed with status " + std::to_string(status));
    std::ifstream in(json);
    nlohmann::json figures = nlohmann::json::parse(in);
    in.close();
    std::filesystem::remove(json);
    figures["seconds"] = clock.seconds();
    return figures;
  }
} // namespace dsemfem
