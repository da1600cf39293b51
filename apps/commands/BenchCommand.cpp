#include "apps/commands/BenchCommand.h"

#include "apps/bench/CantileverStaticBenchmark.h"
#include "apps/bench/DsemSlabBenchmark.h"
#include "apps/bench/ElasticKernelBenchmark.h"
#include "apps/bench/FemBenchmark.h"
#include "apps/bench/HybridBenchmark.h"
#include "apps/bench/KernelFeaturesBenchmark.h"
#include "apps/bench/KernelScalingBenchmark.h"
#include "apps/bench/RooflineBenchmark.h"
#include "apps/bench/StaticScalingBenchmark.h"
#include "dsem/base/ExitCode.h"
#include "dsem/base/InputError.h"
#include "dsem/io/AtomicFile.h"

#include <boost/program_options.hpp>
#include <mpi.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

namespace dsemfem
{
  namespace po = boost::program_options;

  namespace
  {
    std::vector<std::unique_ptr<Benchmark>> all_benchmarks()
    {
      std::vector<std::unique_ptr<Benchmark>> list;
      list.push_back(std::make_unique<ElasticKernelBenchmark>());
      list.push_back(std::make_unique<KernelScalingBenchmark>());
      list.push_back(std::make_unique<KernelFeaturesBenchmark>());
      list.push_back(std::make_unique<RooflineBenchmark>());
      list.push_back(std::make_unique<CantileverStaticBenchmark>());
      list.push_back(std::make_unique<StaticScalingBenchmark>());
      list.push_back(std::make_unique<FemBenchmark>());
      list.push_back(std::make_unique<HybridBenchmark>());
      list.push_back(std::make_unique<DsemSlabBenchmark>());
      return list;
    }
  } // namespace

  int BenchCommand::main(const std::vector<std::string> &arguments)
  {
    po::options_description options("dsemfem bench options");
    options.add_options()("help,h", "show this help")("list", "list the benchmarks")(
      "repeat,r", po::value<unsigned int>()->default_value(3), "repeats per measurement (medians are reported)")(
      "out,o", po::value<std::string>()->default_value("bench"), "folder for the JSON results");
    po::options_description hidden;
    hidden.add_options()("names", po::value<std::vector<std::string>>(), "benchmarks");
    po::options_description all;
    all.add(options).add(hidden);
    po::positional_options_description positional;
    positional.add("names", -1);
    po::variables_map vm;
    try
      {
        po::store(po::command_line_parser(arguments).options(all).positional(positional).run(), vm);
        po::notify(vm);
      }
    catch (const po::error &e)
      {
        throw dsem::InputError("dsemfem bench arguments", e.what(), "see dsemfem bench --help");
      }
    auto benchmarks = all_benchmarks();
    if (vm.count("help") || vm.count("list"))
      {
        std::cout << "Usage: dsemfem bench [NAME ...] [--repeat N] [--out DIR]\n\n" << options << "\nBenchmarks:\n";
        for (const auto &b : benchmarks)
          std::cout << "  " << b->name() << ": " << b->description() << "\n";
        return dsem::exit_success;
      }
    const unsigned int repeats = vm["repeat"].as<unsigned int>();
    if (repeats < 1)
      throw dsem::InputError("--repeat", "0", "an integer >= 1");
    std::vector<std::string> names = vm.count("names") ? vm["names"].as<std::vector<std::string>>() : std::vector<std::string>{};
    if (names.empty())
      for (const auto &b : benchmarks)
        names.push_back(b->name());
    std::vector<Benchmark *> selected;
    for (const std::string &name : names)
      {
        Benchmark *found = nullptr;
        for (const auto &b : benchmarks)
          if (b->name() == name)
            found = b.get();
        if (!found)
          {
            std::string known;
            for (const auto &b : benchmarks)
              known += (known.empty() ? "" : ", ") + b->name();
            throw dsem::InputError("benchmark name", name, known);
          }
        selected.push_back(found);
      }
    // Under mpirun (dsem-slabs) every rank measures; rank 0 alone reports and writes.
    int rank = 0, n_ranks = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &n_ranks);
    const std::filesystem::path out = vm["out"].as<std::string>();
    if (rank == 0)
      std::filesystem::create_directories(out);
    for (Benchmark *b : selected)
      {
        if (rank == 0)
          std::cout << "== " << b->name() << ": " << b->description() << "\n";
        nlohmann::json result = b->run(repeats);
        result["benchmark"] = b->name();
        result["hardware_threads"] = std::thread::hardware_concurrency();
        const std::string suffix = n_ranks > 1 ? "_np" + std::to_string(n_ranks) : "";
        const std::filesystem::path file = out / ("bench_" + b->name() + suffix + ".json");
        if (rank != 0)
          continue;
        dsem::AtomicFile::write(file, result.dump(2) + "\n");
        std::cout << "   -> " << file.string() << "\n";
      }
    return dsem::exit_success;
  }
} // namespace dsemfem
