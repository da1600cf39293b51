// One HDF5 checkpoint file (DSEM and FEM checkpoints): flat named datasets of doubles or bytes
// and string attributes, a format name and a scene fingerprint. Written to a temporary file that
// commit() renames over the target, so a crash never leaves a half-written checkpoint; opened
// for reading only when it is a readable checkpoint of the expected format and scene, every
// problem reported as dsem::InputError naming "--restart".
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dsem
{
  class CheckpointFile
  {
  public:
    // For writing: creates the temporary file with the format and fingerprint attributes.
    static CheckpointFile create(const std::filesystem::path &target, const std::string &format,
                                 const std::string &fingerprint);
    // For reading: checks that the file exists, is HDF5, has this format and this fingerprint.
    static CheckpointFile open(const std::filesystem::path &file, const std::string &format,
                               const std::string &expected_fingerprint);
    ~CheckpointFile();
    CheckpointFile(CheckpointFile &&other) noexcept;
    CheckpointFile(const CheckpointFile &) = delete;
    CheckpointFile &operator=(const CheckpointFile &) = delete;

    void write(const std::string &name, const std::vector<double> &values);
    void write(const std::string &name, const std::vector<std::uint8_t> &values);
    // Flushes, closes and renames the temporary file onto the target.
    void commit();

    bool has(const std::string &name) const;
    // Throws InputError when the dataset is missing or unreadable.
    std::vector<double> read_doubles(const std::string &name) const;
    std::vector<std::uint8_t> read_bytes(const std::string &name) const;
    // A dataset that must have exactly n values.
    std::vector<double> read_doubles(const std::string &name, std::size_t n) const;
    [[noreturn]] void refuse(const std::string &why) const;
    const std::filesystem::path &path() const { return path_; }

  private:
    CheckpointFile(hid_t id, std::filesystem::path path, std::filesystem::path target);
    void write_array(const std::string &name, const void *data, std::size_t n, hid_t file_type, hid_t memory_type);
    void read_array(const std::string &name, hid_t memory_type, std::size_t element_size,
                    std::vector<unsigned char> &bytes, std::size_t &n) const;

    hid_t id_;
    std::filesystem::path path_;   // the file open (temporary while writing)
    std::filesystem::path target_; // empty when reading
  };
} // namespace dsem
