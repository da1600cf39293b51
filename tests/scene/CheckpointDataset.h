// Reads one dataset of doubles from a checkpoint (tests compare checkpoints of split and
// unsplit runs); empty when the file or the dataset is missing.
#pragma once

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace dsemfem_test
{
  inline std::vector<double> read_checkpoint_dataset(const std::filesystem::path &file, const std::string &name)
  {
    std::vector<double> v;
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0)
      return v;
    const hid_t set = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    if (set >= 0)
      {
        const hid_t space = H5Dget_space(set);
        hsize_t n = 0;
        H5Sget_simple_extent_dims(space, &n, nullptr);
        v.resize(n);
        if (n > 0)
          H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        H5Sclose(space);
        H5Dclose(set);
      }
    H5Fclose(f);
    return v;
  }

  // max |a - b| / max |a| (infinity for different sizes or an empty a).
  inline double relative_difference(const std::vector<double> &a, const std::vector<double> &b)
  {
    if (a.empty() || a.size() != b.size())
      return std::numeric_limits<double>::infinity();
    double scale = 0, difference = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      {
        scale = std::max(scale, std::abs(a[i]));
        difference = std::max(difference, std::abs(a[i] - b[i]));
      }
    return scale > 0 ? difference / scale : difference;
  }
} // namespace dsemfem_test
