#include "dsem/io/RunFolder.h"

#include "dsem/base/InputError.h"
#include "dsem/io/AtomicFile.h"

#include <iostream>

namespace dsem
{
  namespace fs = std::filesystem;

  bool RunFolder::is_completed(const fs::path &directory) { return fs::exists(directory / summary_file); }

  bool RunFolder::is_run_folder(const fs::path &directory)
  {
    return fs::exists(directory / summary_file) || fs::exists(directory / log_file);
  }

  RunFolder::RunFolder(const fs::path &directory, bool force, bool echo)
    : directory_(directory), echo_(echo)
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
    log_ << line << '\n';
    log_.flush();
    if (echo_)
      std::cout << line << std::endl;
  }

  void RunFolder::write_summary(const nlohmann::json &summary)
  {
    AtomicFile::write(path(summary_file), summary.dump(2) + "\n");
    completed_ = true;
  }

  void RunFolder::record_failure(const std::string &reason)
  {
    message("run failed: " + reason);
    AtomicFile::write(path(failure_file), reason + "\n");
  }
} // namespace dsem
