// Which checkpoints a run folder keeps (Output/checkpoints kept): checkpoint.h5 is always the
// newest; with n kept, the n - 1 before it stay as checkpoint_<step>.h5 (step: the explicit step
// or load step the file holds, zero-padded to 9 digits), so that a long run can be continued from
// an earlier state (dsemfem run --restart FOLDER/checkpoint_000123456.h5), e.g. with a changed
// setting. The older copies are hard links of the file checkpoint.h5 held (no copy of the data;
// a copy where the file system has no hard links); the oldest are removed beyond n - 1. Only
// the folder's writer (rank 0 under mpirun) touches the files; the write itself is the caller's.
#pragma once

#include <cstddef>
#include <deque>
#include <filesystem>
#include <functional>

namespace dsem
{
  class RunFolder;

  class CheckpointRotation
  {
  public:
    static constexpr const char *latest_file = "checkpoint.h5";

    // n_kept >= 1 (1: checkpoint.h5 alone).
    CheckpointRotation(const RunFolder &folder, std::size_t n_kept);

    const std::filesystem::path &latest() const { return latest_; }
    // The name an older checkpoint of `step` is kept under.
    static std::string kept_file(std::size_t step);

    // Keeps what latest() holds (when more than one is kept), then calls write(latest()) (on
    // every rank: checkpoint writes may be collective) and records that latest() now holds `step`.
    void write(std::size_t step, const std::function<void(const std::filesystem::path &)> &write);

  private:
    std::filesystem::path directory_, latest_;
    std::size_t n_kept_;
    bool writer_;
    bool has_latest_ = false;
    std::size_t latest_step_ = 0;
    std::deque<std::size_t> kept_;
  };
} // namespace dsem
