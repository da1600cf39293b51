// Time series of point clouds (sphere centres with fields) as HDF5 data plus an XDMF index that
// ParaView opens ("Xdmf3 Reader"). Each step is an HDF5 group /step_NNNNNN holding "position"
// (n x 3) and one dataset per field; fields constant over the run live in /static and every step
// references them. The XDMF file is rewritten atomically after every completed step and the HDF5
// file flushed first, so the index never points at data that is not on disk.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace dsem
{
  enum class FieldKind
  {
    scalar, // 1 value per point
    vector, // 3 values per point
    tensor  // 9 values per point, row-major
  };

  class XdmfPointWriter
  {
  public:
    // Creates (truncating) directory/name.h5 and directory/name.xdmf.
    XdmfPointWriter(const std::filesystem::path &directory, const std::string &name);
    ~XdmfPointWriter();
    XdmfPointWriter(const XdmfPointWriter &) = delete;
    XdmfPointWriter &operator=(const XdmfPointWriter &) = delete;

    // Fields that do not change (sphere class, weights): stored once, listed in every step.
    void add_static_field(const std::string &name, FieldKind kind, const std::vector<double> &values);
    void add_static_field(const std::string &name, const std::vector<std::int32_t> &values);

    void begin_step(double time, const double *positions, std::size_t n_points);
    void add_field(const std::string &name, FieldKind kind, const double *values);
    void add_field(const std::string &name, const std::int32_t *values);
    void end_step();

    std::size_t n_steps() const { return steps_.size(); }
    std::size_t n_points() const { return n_points_; }
    const std::filesystem::path &h5_path() const { return h5_path_; }
    const std::filesystem::path &xdmf_path() const { return xdmf_path_; }

    static unsigned int n_components(FieldKind kind);

  private:
    struct Field
    {
      std::string name;
      FieldKind kind;
      bool is_integer;
      std::string dataset; // HDF5 path
    };
    struct Step
    {
      double time;
      std::size_t n_points;
      std::string group;
      std::vector<Field> fields;
    };

    void write_dataset(const std::string &path, const void *data, std::size_t n_rows,
                       unsigned int n_cols, bool is_integer);
    void check_name(const std::string &name) const;
    void write_xdmf() const;

    std::filesystem::path h5_path_;
    std::filesystem::path xdmf_path_;
    std::string grid_name_;
    long long file_ = -1; // hid_t, kept opaque so HDF5 headers stay out of this header
    std::size_t n_points_ = 0;
    bool static_points_fixed_ = false;
    bool in_step_ = false;
    std::vector<Field> static_fields_;
    std::vector<Step> steps_;
  };
} // namespace dsem
