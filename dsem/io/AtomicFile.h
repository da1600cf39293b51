// Writes a file so that readers see either the old content or the complete new one: the text
// goes to a temporary file beside the target, which commit() renames over it. Dropping an
// AtomicFile without commit() deletes the temporary and leaves the target untouched.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace dsem
{
  class AtomicFile
  {
  public:
    explicit AtomicFile(std::filesystem::path target);
    ~AtomicFile();
    AtomicFile(const AtomicFile &) = delete;
    AtomicFile &operator=(const AtomicFile &) = delete;

    std::ostream &stream() { return stream_; }
    // Flushes, checks for write errors and renames onto the target. Throws std::runtime_error.
    void commit();

    // Convenience: the whole content at once.
    static void write(const std::filesystem::path &target, const std::string &content);

  private:
    std::filesystem::path target_;
    std::filesystem::path temporary_;
    std::ofstream stream_;
    bool committed_ = false;
  };
} // namespace dsem
