#include "dsem/io/CheckpointRotation.h"

#include "dsem/io/RunFolder.h"

#include <cstdio>
#include <system_error>

namespace dsem
{
  namespace fs = std::filesystem;

  CheckpointRotation::CheckpointRotation(const RunFolder &folder, std::size_t n_kept)
    : directory_(folder.directory()), latest_(folder.path(latest_file)), n_kept_(n_kept < 1 ? 1 : n_kept),
      writer_(folder.is_writer())
  {}

  std::string CheckpointRotation::kept_file(std::size_t step)
  {
    char name[48];
    std::snprintf(name, sizeof name, "checkpoint_%09zu.h5", step);
    return name;
  }

  void CheckpointRotation::write(std::size_t step, const std::function<void(const fs::path &)> &write)
  {
    // A rewrite at the step checkpoint.h5 already holds is no older state: nothing to keep.
    if (writer_ && n_kept_ > 1 && has_latest_ && latest_step_ != step && fs::exists(latest_))
      {
        const fs::path kept = directory_ / kept_file(latest_step_);
        fs::remove(kept);
        std::error_code linked;
        fs::create_hard_link(latest_, kept, linked);
        if (linked)
          fs::copy_file(latest_, kept);
        kept_.push_back(latest_step_);
        while (kept_.size() > n_kept_ - 1)
          {
            fs::remove(directory_ / kept_file(kept_.front()));
            kept_.pop_front();
          }
      }
    // The write replaces checkpoint.h5 by a rename, so the link keeps the old file's data.
    write(latest_);
    has_latest_ = true, latest_step_ = step;
  }
} // namespace dsem
