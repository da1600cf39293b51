#include "dsem/io/RunFolder.h"

#include "dsem/base/InputError.h"
#include "dsem/io/AtomicFile.h"

// The C interface only (dsem_base links MPI::MPI_C, not the deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <iostream>

namespace dsem
{
  namespace fs = std::filesystem;

  namespace
  {
    // Rank and size in MPI_COMM_WORLD; 0 and 1 when MPI is not running.
    std::pair<int, int> mpi_rank_and_size()
    {
      int initialized = 0, finalized = 0;
      MPI_Initialized(&initialized);
      MPI_Finalized(&finalized);
      if (!initialized || finalized)
        return {0, 1};
      int rank = 0, size = 1;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank);
      MPI_Comm_size(MPI_COMM_WORLD, &size);
      return {rank, size};
    }

    void broadcast(std::string &text, int size)
    {
      if (size < 2)
        return;
      unsigned long n = text.size();
      MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG, 0, MPI_COMM_WORLD);
      text.resize(n);
      MPI_Bcast(text.data(), int(n), MPI_CHAR, 0, MPI_COMM_WORLD);
    }
  } // namespace

  bool RunFolder::is_completed(const fs::path &directory) { return fs::exists(directory / summary_file); }

  bool RunFolder::is_run_folder(const fs::path &directory)
  {
    return fs::exists(directory / summary_file) || fs::exists(directory / log_file);
  }

  RunFolder::RunFolder(const fs::path &directory, bool force, bool echo)
    : directory_(directory), echo_(echo)
  {
    // Under mpirun only rank 0 touches the folder (the FEM's ranks write their fields through
    // collective HDF5 calls into it); the others wait until it exists, and a refusal reaches all.
    const auto [rank, size] = mpi_rank_and_size();
    writer_ = rank == 0;
    std::string error[3];
    if (writer_)
      {
        try
          {
            prepare(force);
          }
        catch (const InputError &e)
          {
            error[0] = e.parameter(), error[1] = e.value(), error[2] = e.allowed();
            if (error[0].empty())
              error[0] = "--out";
          }
      }
    for (auto &text : error)
      broadcast(text, size);
    if (!error[0].empty())
      throw InputError(error[0], error[1], error[2]);
  }

  void RunFolder::prepare(bool force)
  {
    if (fs::exists(directory_))
      {
        if (!fs::is_directory(directory_))
          throw InputError("--out", directory_.string(), "a directory path (this is an existing file)");
        const bool empty = fs::is_empty(directory_);
        if (!empty)
          {
            if (is_completed(directory_) && !force)
              throw InputError("--out", directory_.string(),
                               "a folder without a completed run; it holds summary.json (pass --force to overwrite)");
            if (!is_run_folder(directory_))
              throw InputError("--out", directory_.string(),
                               "an empty folder or a dsemfem run folder (it has files but no log.txt)");
            // Old run: remove it whole so no stale field or history survives next to the new one.
            fs::remove(directory_ / summary_file); // first, so an interruption cannot leave it behind
            for (const auto &entry : fs::directory_iterator(directory_))
              fs::remove_all(entry.path());
          }
      }
    fs::create_directories(directory_);
    log_.open(directory_ / log_file, std::ios::out | std::ios::trunc);
    if (!log_)
      throw InputError("--out", directory_.string(), "a writable directory");
  }

  void RunFolder::message(const std::string &line)
  {
    if (!writer_)
      return;
    log_ << line << '\n';
    log_.flush();
    if (echo_)
      std::cout << line << std::endl;
  }

  void RunFolder::write_summary(const nlohmann::json &summary)
  {
    if (writer_)
      AtomicFile::write(path(summary_file), summary.dump(2) + "\n");
    completed_ = true;
  }

  void RunFolder::record_failure(const std::string &reason)
  {
    message("run failed: " + reason);
    if (writer_)
      AtomicFile::write(path(failure_file), reason + "\n");
  }
} // namespace dsem
