// The XDMF+HDF5 point writer: read the data back with the HDF5 library (values, shapes, times)
// and check that the XDMF index references only datasets that exist, with matching shapes.
#include "dsem/io/XdmfPointWriter.h"

#include <hdf5.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;

namespace
{
  std::vector<hsize_t> dataset_shape(hid_t file, const std::string &path)
  {
    const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    if (set < 0)
      return {};
    const hid_t space = H5Dget_space(set);
    const int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> dims(rank);
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    H5Sclose(space);
    H5Dclose(set);
    return dims;
  }

  std::vector<double> read_doubles(hid_t file, const std::string &path, std::size_t n)
  {
    std::vector<double> v(n);
    const hid_t set = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
    H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(set);
    return v;
  }

  std::string slurp(const fs::path &p)
  {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
} // namespace

TEST(XdmfPointWriter, DataReadsBackAndIndexReferencesExistingDatasets)
{
  const fs::path dir = fs::temp_directory_path() / "dsemfem_xdmf_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::size_t n = 5;
  {
    dsem::XdmfPointWriter writer(dir, "spheres");
    writer.add_static_field("class", std::vector<std::int32_t>{0, 1, 2, 3, 0});
    for (int s = 0; s < 3; ++s)
      {
        std::vector<double> x(3 * n), u(3 * n), stress(9 * n), energy(n);
        for (std::size_t i = 0; i < n; ++i)
          {
            for (int d = 0; d < 3; ++d)
              {
                x[3 * i + d] = i + 0.1 * d + s;
                u[3 * i + d] = s * 1e-3 * (d + 1);
              }
            for (int c = 0; c < 9; ++c)
              stress[9 * i + c] = 100.0 * s + 10.0 * i + c;
            energy[i] = s * 0.5 + i;
          }
        writer.begin_step(0.25 * s, x.data(), n);
        writer.add_field("displacement", dsem::FieldKind::vector, u.data());
        writer.add_field("stress", dsem::FieldKind::tensor, stress.data());
        writer.add_field("energy", dsem::FieldKind::scalar, energy.data());
        // Mid-step the index lists only completed steps.
        const std::string mid = slurp(dir / "spheres.xdmf");
        EXPECT_EQ(std::count(mid.begin(), mid.end(), '\n') > 0, true);
        EXPECT_EQ(std::regex_search(mid, std::regex("step_00000" + std::to_string(s) + "\"")), false);
        writer.end_step();
      }
    EXPECT_EQ(writer.n_steps(), 3u);
  }

  const hid_t file = H5Fopen((dir / "spheres.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  EXPECT_EQ(dataset_shape(file, "/step_000002/position"), (std::vector<hsize_t>{n, 3}));
  EXPECT_EQ(dataset_shape(file, "/step_000001/stress"), (std::vector<hsize_t>{n, 9}));
  EXPECT_EQ(dataset_shape(file, "/step_000000/energy"), (std::vector<hsize_t>{n}));
  EXPECT_EQ(dataset_shape(file, "/static/class"), (std::vector<hsize_t>{n}));
  const std::vector<double> stress = read_doubles(file, "/step_000002/stress", 9 * n);
  EXPECT_EQ(stress[9 * 3 + 4], 200.0 + 30.0 + 4.0);
  const std::vector<double> u = read_doubles(file, "/step_000001/displacement", 3 * n);
  EXPECT_EQ(u[3 * 4 + 2], 1e-3 * 3);
  for (int s = 0; s < 3; ++s)
    {
      const std::string group = "/step_00000" + std::to_string(s);
      const hid_t attribute = H5Aopen_by_name(file, group.c_str(), "time", H5P_DEFAULT, H5P_DEFAULT);
      double t = -1;
      H5Aread(attribute, H5T_NATIVE_DOUBLE, &t);
      H5Aclose(attribute);
      EXPECT_EQ(t, 0.25 * s);
    }

  // Every DataItem of the index names an existing dataset of the stated shape.
  const std::string xdmf = slurp(dir / "spheres.xdmf");
  const std::regex item(R"(<DataItem Dimensions=\"([0-9 ]+)\"[^>]*>spheres\.h5:([^<]+)</DataItem>)");
  std::size_t n_items = 0;
  for (auto it = std::sregex_iterator(xdmf.begin(), xdmf.end(), item); it != std::sregex_iterator(); ++it)
    {
      ++n_items;
      std::istringstream dims_text((*it)[1].str());
      std::vector<hsize_t> dims;
      hsize_t d;
      while (dims_text >> d)
        dims.push_back(d);
      EXPECT_EQ(dataset_shape(file, (*it)[2].str()), dims) << (*it)[2].str();
    }
  EXPECT_EQ(n_items, 3u * (1 + 1 + 3)); // per step: position, static class, 3 fields
  const std::regex times("<Time Value=\"([^\"]+)\"/>");
  std::vector<double> listed;
  for (auto it = std::sregex_iterator(xdmf.begin(), xdmf.end(), times); it != std::sregex_iterator(); ++it)
    listed.push_back(std::stod((*it)[1].str()));
  EXPECT_EQ(listed, (std::vector<double>{0.0, 0.25, 0.5}));
  H5Fclose(file);
  fs::remove_all(dir);
}

TEST(XdmfPointWriter, RejectsMismatchedPointCountsAndMisuse)
{
  const fs::path dir = fs::temp_directory_path() / "dsemfem_xdmf_test2";
  fs::remove_all(dir);
  fs::create_directories(dir);
  dsem::XdmfPointWriter writer(dir, "p");
  writer.add_static_field("w", dsem::FieldKind::scalar, {1.0, 2.0});
  std::vector<double> x(9, 0.0);
  EXPECT_THROW(writer.begin_step(0.0, x.data(), 3), std::invalid_argument);
  EXPECT_THROW(writer.add_field("u", dsem::FieldKind::vector, x.data()), std::logic_error);
  EXPECT_THROW(writer.end_step(), std::logic_error);
  EXPECT_THROW(writer.add_static_field("bad name", dsem::FieldKind::scalar, {1.0, 2.0}), std::invalid_argument);
  fs::remove_all(dir);
}
