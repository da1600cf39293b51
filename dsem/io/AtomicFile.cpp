#include "dsem/io/AtomicFile.h"

#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace dsem
{
  AtomicFile::AtomicFile(std::filesystem::path target)
    : target_(std::move(target))
    , temporary_(target_.string() + ".tmp." + std::to_string(::getpid()))
    , stream_(temporary_, std::ios::out | std::ios::trunc)
  {
    if (!stream_)
      throw std::runtime_error("cannot open '" + temporary_.string() + "' for writing");
  }

  AtomicFile::~AtomicFile()
  {
    if (!committed_)
      {
        stream_.close();
        std::error_code ignored;
        std::filesystem::remove(temporary_, ignored);
      }
  }

  void AtomicFile::commit()
  {
    stream_.flush();
    const bool ok = static_cast<bool>(stream_);
    stream_.close();
    if (!ok || stream_.fail())
      throw std::runtime_error("write error on '" + temporary_.string() + "'");
    std::filesystem::rename(temporary_, target_);
    committed_ = true;
  }

  void AtomicFile::write(const std::filesystem::path &target, const std::string &content)
  {
    AtomicFile file(target);
    file.stream() << content;
    file.commit();
  }
} // namespace dsem
