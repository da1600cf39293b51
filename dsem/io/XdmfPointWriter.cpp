#include "dsem/io/XdmfPointWriter.h"

#include "dsem/io/AtomicFile.h"

#include <hdf5.h>

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace dsem
{
  namespace
  {
    void check_h5(herr_t status, const std::string &what)
    {
      if (status < 0)
        throw std::runtime_error("HDF5 error: " + what);
    }
  } // namespace

  unsigned int XdmfPointWriter::n_components(FieldKind kind)
  {
    switch (kind)
      {
      case FieldKind::scalar: return 1;
      case FieldKind::vector: return 3;
      case FieldKind::tensor: return 9;
      }
    return 1;
  }

  XdmfPointWriter::XdmfPointWriter(const std::filesystem::path &directory, const std::string &name)
    : h5_path_(directory / (name + ".h5")), xdmf_path_(directory / (name + ".xdmf")), grid_name_(name)
  {
    check_name(name);
    const hid_t file = H5Fcreate(h5_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0)
      throw std::runtime_error("cannot create HDF5 file '" + h5_path_.string() + "'");
    file_ = file;
    write_xdmf(); // a valid, empty series from the start
  }

  XdmfPointWriter::~XdmfPointWriter()
  {
    if (file_ >= 0)
      H5Fclose(static_cast<hid_t>(file_));
  }

  void XdmfPointWriter::check_name(const std::string &name) const
  {
    if (name.empty() || name.find_first_of("/<>&\"' ") != std::string::npos)
      throw std::invalid_argument("XDMF field/grid name '" + name + "' must be non-empty without / < > & quotes or spaces");
  }

  void XdmfPointWriter::write_dataset(const std::string &path, const void *data, std::size_t n_rows,
                                      unsigned int n_cols, bool is_integer)
  {
    const hid_t file = static_cast<hid_t>(file_);
    const hsize_t dims[2] = {static_cast<hsize_t>(n_rows), static_cast<hsize_t>(n_cols)};
    const hid_t space = H5Screate_simple(n_cols == 1 ? 1 : 2, dims, nullptr);
    const hid_t type = is_integer ? H5T_NATIVE_INT32 : H5T_NATIVE_DOUBLE;
    const hid_t file_type = is_integer ? H5T_STD_I32LE : H5T_IEEE_F64LE;
    const hid_t set = H5Dcreate2(file, path.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (set < 0)
      {
        H5Sclose(space);
        throw std::runtime_error("HDF5: cannot create dataset '" + path + "' in " + h5_path_.string());
      }
    const herr_t status = n_rows > 0 ? H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
    H5Dclose(set);
    H5Sclose(space);
    check_h5(status, "writing '" + path + "'");
  }

  void XdmfPointWriter::add_static_field(const std::string &name, FieldKind kind,
                                         const std::vector<double> &values)
  {
    check_name(name);
    const unsigned int nc = n_components(kind);
    if (values.size() % nc != 0)
      throw std::invalid_argument("static field '" + name + "': size not a multiple of its components");
    const std::size_t n = values.size() / nc;
    if ((static_points_fixed_ || !steps_.empty()) && n != n_points_)
      throw std::invalid_argument("static field '" + name + "' has " + std::to_string(n) + " points, expected " +
                                  std::to_string(n_points_));
    if (static_fields_.empty())
      check_h5(H5Gclose(H5Gcreate2(static_cast<hid_t>(file_), "/static", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)),
               "creating /static");
    n_points_ = n;
    static_points_fixed_ = true;
    const std::string path = "/static/" + name;
    write_dataset(path, values.data(), n, nc, false);
    static_fields_.push_back({name, kind, false, path});
  }

  void XdmfPointWriter::add_static_field(const std::string &name, const std::vector<std::int32_t> &values)
  {
    check_name(name);
    if ((static_points_fixed_ || !steps_.empty()) && values.size() != n_points_)
      throw std::invalid_argument("static field '" + name + "' has the wrong number of points");
    if (static_fields_.empty())
      check_h5(H5Gclose(H5Gcreate2(static_cast<hid_t>(file_), "/static", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)),
               "creating /static");
    n_points_ = values.size();
    static_points_fixed_ = true;
    const std::string path = "/static/" + name;
    write_dataset(path, values.data(), values.size(), 1, true);
    static_fields_.push_back({name, FieldKind::scalar, true, path});
  }

  void XdmfPointWriter::begin_step(double time, const double *positions, std::size_t n_points)
  {
    if (in_step_)
      throw std::logic_error("XdmfPointWriter::begin_step called twice without end_step");
    if (static_points_fixed_ && n_points != n_points_)
      throw std::invalid_argument("step has " + std::to_string(n_points) + " points but the static fields have " +
                                  std::to_string(n_points_));
    n_points_ = n_points;
    char group[32];
    std::snprintf(group, sizeof group, "/step_%06zu", steps_.size());
    const hid_t g = H5Gcreate2(static_cast<hid_t>(file_), group, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0)
      throw std::runtime_error(std::string("HDF5: cannot create group ") + group);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attribute = H5Acreate2(g, "time", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t status = H5Awrite(attribute, H5T_NATIVE_DOUBLE, &time);
    H5Aclose(attribute);
    H5Sclose(space);
    H5Gclose(g);
    check_h5(status, "writing the time attribute");
    steps_.push_back({time, n_points, group, {}});
    in_step_ = true;
    write_dataset(steps_.back().group + "/position", positions, n_points, 3, false);
  }

  void XdmfPointWriter::add_field(const std::string &name, FieldKind kind, const double *values)
  {
    if (!in_step_)
      throw std::logic_error("XdmfPointWriter::add_field outside begin_step/end_step");
    check_name(name);
    Step &step = steps_.back();
    const std::string path = step.group + "/" + name;
    write_dataset(path, values, n_points_, n_components(kind), false);
    step.fields.push_back({name, kind, false, path});
  }

  void XdmfPointWriter::add_field(const std::string &name, const std::int32_t *values)
  {
    if (!in_step_)
      throw std::logic_error("XdmfPointWriter::add_field outside begin_step/end_step");
    check_name(name);
    Step &step = steps_.back();
    const std::string path = step.group + "/" + name;
    write_dataset(path, values, n_points_, 1, true);
    step.fields.push_back({name, FieldKind::scalar, true, path});
  }

  void XdmfPointWriter::end_step()
  {
    if (!in_step_)
      throw std::logic_error("XdmfPointWriter::end_step without begin_step");
    check_h5(H5Fflush(static_cast<hid_t>(file_), H5F_SCOPE_GLOBAL), "flushing " + h5_path_.string());
    in_step_ = false;
    write_xdmf();
  }

  void XdmfPointWriter::write_xdmf() const
  {
    const std::string h5_name = h5_path_.filename().string();
    std::ostringstream x;
    x.precision(17);
    x << "<?xml version=\"1.0\" ?>\n"
      << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
      << "<Xdmf Version=\"3.0\">\n  <Domain>\n"
      << "    <Grid Name=\"" << grid_name_ << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    const std::size_t completed = in_step_ ? steps_.size() - 1 : steps_.size();
    for (std::size_t s = 0; s < completed; ++s)
      {
        const Step &step = steps_[s];
        const std::string n = std::to_string(step.n_points);
        auto data_item = [&](const Field &f) {
          std::ostringstream d;
          const unsigned int nc = n_components(f.kind);
          d << "<DataItem Dimensions=\"" << n << (nc > 1 ? " " + std::to_string(nc) : "") << "\" NumberType=\""
            << (f.is_integer ? "Int\" Precision=\"4\"" : "Float\" Precision=\"8\"") << " Format=\"HDF\">" << h5_name
            << ":" << f.dataset << "</DataItem>";
          return d.str();
        };
        x << "      <Grid Name=\"" << step.group.substr(1) << "\" GridType=\"Uniform\">\n"
          << "        <Time Value=\"" << step.time << "\"/>\n"
          << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
          << "        <Geometry GeometryType=\"XYZ\">\n          "
          << data_item({"position", FieldKind::vector, false, step.group + "/position"})
          << "\n        </Geometry>\n";
        auto attribute = [&](const Field &f) {
          const char *type = f.kind == FieldKind::scalar ? "Scalar" : f.kind == FieldKind::vector ? "Vector" : "Tensor";
          x << "        <Attribute Name=\"" << f.name << "\" AttributeType=\"" << type << "\" Center=\"Node\">\n"
            << "          " << data_item(f) << "\n        </Attribute>\n";
        };
        for (const Field &f : static_fields_)
          attribute(f);
        for (const Field &f : step.fields)
          attribute(f);
        x << "      </Grid>\n";
      }
    x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
    AtomicFile::write(xdmf_path_, x.str());
  }
} // namespace dsem
