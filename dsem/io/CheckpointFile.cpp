#include "dsem/io/CheckpointFile.h"

#include "dsem/base/InputError.h"

#include <cstring>
#include <stdexcept>
#include <unistd.h>

namespace dsem
{
  namespace
  {
    void write_attribute(hid_t file, const std::string &name, const std::string &value)
    {
      const hid_t type = H5Tcopy(H5T_C_S1);
      H5Tset_size(type, value.size() + 1);
      const hid_t space = H5Screate(H5S_SCALAR);
      const hid_t attribute = H5Acreate2(file, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(attribute, type, value.c_str());
      H5Aclose(attribute);
      H5Sclose(space);
      H5Tclose(type);
    }

    std::string read_attribute(hid_t file, const std::string &name)
    {
      if (H5Aexists(file, name.c_str()) <= 0)
        return "";
      const hid_t attribute = H5Aopen(file, name.c_str(), H5P_DEFAULT);
      const hid_t type = H5Aget_type(attribute);
      const std::size_t size = H5Tget_size(type);
      std::string value(size, '\0');
      const hid_t memory = H5Tcopy(H5T_C_S1);
      H5Tset_size(memory, size);
      H5Aread(attribute, memory, value.data());
      H5Tclose(memory);
      H5Tclose(type);
      H5Aclose(attribute);
      value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
      return value;
    }

    // A corrupt file is reported by us, not by HDF5's error stack on stderr.
    class QuietHdf5
    {
    public:
      QuietHdf5()
      {
        H5Eget_auto2(H5E_DEFAULT, &handler_, &data_);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
      }
      ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, handler_, data_); }

    private:
      H5E_auto2_t handler_;
      void *data_;
    };
  } // namespace

  CheckpointFile::CheckpointFile(hid_t id, std::filesystem::path path, std::filesystem::path target)
    : id_(id), path_(std::move(path)), target_(std::move(target))
  {}

  CheckpointFile::CheckpointFile(CheckpointFile &&other) noexcept
    : id_(other.id_), path_(std::move(other.path_)), target_(std::move(other.target_))
  {
    other.id_ = -1;
  }

  CheckpointFile::~CheckpointFile()
  {
    if (id_ >= 0)
      H5Fclose(id_);
    // An uncommitted temporary file is not a checkpoint.
    if (!target_.empty())
      {
        std::error_code ignored;
        std::filesystem::remove(path_, ignored);
      }
  }

  CheckpointFile CheckpointFile::create(const std::filesystem::path &target, const std::string &format,
                                        const std::string &fingerprint)
  {
    const std::filesystem::path temporary = target.string() + ".tmp." + std::to_string(::getpid());
    const hid_t id = H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (id < 0)
      throw std::runtime_error("cannot create checkpoint " + temporary.string());
    CheckpointFile file(id, temporary, target);
    write_attribute(id, "format", format);
    write_attribute(id, "fingerprint", fingerprint);
    return file;
  }

  CheckpointFile CheckpointFile::open(const std::filesystem::path &file, const std::string &format,
                                      const std::string &expected_fingerprint)
  {
    const std::string path = file.string();
    if (!std::filesystem::is_regular_file(file))
      throw InputError("--restart", path, "an existing checkpoint file (checkpoint.h5 of a run folder)");
    const QuietHdf5 quiet;
    const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id < 0)
      throw InputError("--restart", path, "a readable HDF5 checkpoint (the file is corrupt or not HDF5)");
    CheckpointFile f(id, file, {});
    if (read_attribute(id, "format") != format)
      f.refuse("a " + format + " (format attribute missing or different)");
    const std::string fingerprint = read_attribute(id, "fingerprint");
    if (fingerprint != expected_fingerprint)
      f.refuse("a checkpoint of this scene; it was written for a different one:\n  checkpoint: " + fingerprint +
               "\n  scene:      " + expected_fingerprint);
    return f;
  }

  void CheckpointFile::refuse(const std::string &why) const { throw InputError("--restart", path_.string(), why); }

  void CheckpointFile::write_array(const std::string &name, const void *data, std::size_t n, hid_t file_type,
                                   hid_t memory_type)
  {
    const hsize_t dims[1] = {static_cast<hsize_t>(n)};
    const hid_t space = H5Screate_simple(1, dims, nullptr);
    const hid_t set = H5Dcreate2(id_, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t status = set >= 0 && n > 0 ? H5Dwrite(set, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
    if (set >= 0)
      H5Dclose(set);
    H5Sclose(space);
    if (set < 0 || status < 0)
      throw std::runtime_error("HDF5: cannot write checkpoint dataset " + name);
  }

  void CheckpointFile::write(const std::string &name, const std::vector<double> &values)
  {
    write_array(name, values.data(), values.size(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
  }

  void CheckpointFile::write(const std::string &name, const std::vector<std::uint8_t> &values)
  {
    write_array(name, values.data(), values.size(), H5T_STD_U8LE, H5T_NATIVE_UINT8);
  }

  void CheckpointFile::commit()
  {
    if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0)
      throw std::runtime_error("cannot flush checkpoint " + path_.string());
    H5Fclose(id_);
    id_ = -1;
    std::filesystem::rename(path_, target_);
    target_.clear();
  }

  bool CheckpointFile::has(const std::string &name) const { return H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0; }

  void CheckpointFile::read_array(const std::string &name, hid_t memory_type, std::size_t element_size,
                                  std::vector<unsigned char> &bytes, std::size_t &n) const
  {
    const QuietHdf5 quiet;
    const hid_t set = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
    if (set < 0)
      refuse("a complete dsemfem checkpoint (dataset '" + name + "' is missing)");
    const hid_t space = H5Dget_space(set);
    hsize_t count = 0;
    H5Sget_simple_extent_dims(space, &count, nullptr);
    n = count;
    bytes.resize(n * element_size);
    const herr_t status = n > 0 ? H5Dread(set, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) : 0;
    H5Sclose(space);
    H5Dclose(set);
    if (status < 0)
      refuse("a readable dsemfem checkpoint (dataset '" + name + "' is corrupt)");
  }

  std::vector<double> CheckpointFile::read_doubles(const std::string &name) const
  {
    std::vector<unsigned char> bytes;
    std::size_t n = 0;
    read_array(name, H5T_NATIVE_DOUBLE, sizeof(double), bytes, n);
    std::vector<double> v(n);
    if (n > 0)
      std::memcpy(v.data(), bytes.data(), n * sizeof(double));
    return v;
  }

  std::vector<double> CheckpointFile::read_doubles(const std::string &name, std::size_t n) const
  {
    std::vector<double> v = read_doubles(name);
    if (v.size() != n)
      refuse("a consistent dsemfem checkpoint (dataset '" + name + "' has " + std::to_string(v.size()) +
             " values, this scene needs " + std::to_string(n) + ")");
    return v;
  }

  std::vector<std::uint8_t> CheckpointFile::read_bytes(const std::string &name) const
  {
    std::vector<unsigned char> bytes;
    std::size_t n = 0;
    read_array(name, H5T_NATIVE_UINT8, 1, bytes, n);
    return std::vector<std::uint8_t>(bytes.begin(), bytes.end());
  }
} // namespace dsem
