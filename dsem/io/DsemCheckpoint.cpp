#include "dsem/io/DsemCheckpoint.h"

#include "dsem/base/InputError.h"

#include <hdf5.h>

#include <stdexcept>
#include <unistd.h>

namespace dsem
{
  namespace
  {
    constexpr const char *format_name = "dsemfem DSEM checkpoint 1";

    class File
    {
    public:
      explicit File(hid_t id) : id_(id) {}
      ~File()
      {
        if (id_ >= 0)
          H5Fclose(id_);
      }
      hid_t id() const { return id_; }

    private:
      hid_t id_;
    };

    void write_array(hid_t file, const std::string &name, const void *data, std::size_t n, hid_t file_type,
                     hid_t memory_type)
    {
      const hsize_t dims[1] = {static_cast<hsize_t>(n)};
      const hid_t space = H5Screate_simple(1, dims, nullptr);
      const hid_t set = H5Dcreate2(file, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      const herr_t status = set >= 0 && n > 0 ? H5Dwrite(set, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
      if (set >= 0)
        H5Dclose(set);
      H5Sclose(space);
      if (set < 0 || status < 0)
        throw std::runtime_error("HDF5: cannot write checkpoint dataset " + name);
    }

    void write_doubles(hid_t file, const std::string &name, const std::vector<double> &v)
    {
      write_array(file, name, v.data(), v.size(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
    }

    void write_field(hid_t file, const std::string &name, const VectorField &f)
    {
      write_doubles(file, name + "_x", f.x);
      write_doubles(file, name + "_y", f.y);
      write_doubles(file, name + "_z", f.z);
    }

    std::vector<double> read_doubles(hid_t file, const std::string &name, const std::string &path)
    {
      const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
      if (set < 0)
        throw InputError("--restart", path, "a complete dsemfem checkpoint (dataset '" + name + "' is missing)");
      const hid_t space = H5Dget_space(set);
      hsize_t n = 0;
      H5Sget_simple_extent_dims(space, &n, nullptr);
      std::vector<double> v(n);
      const herr_t status = n > 0 ? H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) : 0;
      H5Sclose(space);
      H5Dclose(set);
      if (status < 0)
        throw InputError("--restart", path, "a readable dsemfem checkpoint (dataset '" + name + "' is corrupt)");
      return v;
    }

    bool has(hid_t file, const std::string &name) { return H5Lexists(file, name.c_str(), H5P_DEFAULT) > 0; }

    VectorField read_field(hid_t file, const std::string &name, const std::string &path)
    {
      VectorField f;
      f.x = read_doubles(file, name + "_x", path);
      f.y = read_doubles(file, name + "_y", path);
      f.z = read_doubles(file, name + "_z", path);
      if (f.y.size() != f.x.size() || f.z.size() != f.x.size())
        throw InputError("--restart", path, "a consistent dsemfem checkpoint ('" + name + "' components differ)");
      return f;
    }

    void write_string(hid_t file, const std::string &name, const std::string &value)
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

    std::string read_string(hid_t file, const std::string &name)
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
  } // namespace

  void DsemCheckpoint::write(const std::filesystem::path &file, const Content &c)
  {
    const std::filesystem::path temporary = file.string() + ".tmp." + std::to_string(::getpid());
    {
      File f(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
      if (f.id() < 0)
        throw std::runtime_error("cannot create checkpoint " + temporary.string());
      const ExplicitIntegrator::Snapshot &s = c.snapshot;
      write_string(f.id(), "format", format_name);
      write_string(f.id(), "fingerprint", c.fingerprint);
      const EnergyBalance &e = s.energies;
      write_doubles(f.id(), "scalars",
                    {s.time, s.load_time, s.time_step, s.frozen ? 1.0 : 0.0, double(s.n_steps), s.kinetic_free,
                     s.last_dissipation, s.fracture_energy, s.max_overlap, double(s.n_broken), s.state.plastic_work});
      write_doubles(f.id(), "energies",
                    {e.kinetic, e.kinetic_staggered, e.strain, e.external_work, e.dissipated, e.initial, e.energy_in,
                     e.peak_strain});
      write_field(f.id(), "u", s.u);
      write_field(f.id(), "v", s.v);
      write_field(f.id(), "f_int", s.f_int);
      if (s.f_int_old.size() > 0)
        write_field(f.id(), "f_int_old", s.f_int_old);
      write_doubles(f.id(), "reaction", s.reaction);
      write_doubles(f.id(), "v_constrained_old", s.v_constrained_old);
      write_array(f.id(), "bond_states", c.bond_states.data(), c.bond_states.size(), H5T_STD_U8LE, H5T_NATIVE_UINT8);
      if (!s.state.plastic_strain.empty())
        {
          write_doubles(f.id(), "plastic_strain", s.state.plastic_strain);
          write_doubles(f.id(), "equivalent_plastic_strain", s.state.equivalent_plastic_strain);
        }
      if (!s.state.bond_plastic_elongation.empty())
        write_doubles(f.id(), "bond_plastic_elongation", s.state.bond_plastic_elongation);
      if (H5Fflush(f.id(), H5F_SCOPE_GLOBAL) < 0)
        throw std::runtime_error("cannot flush checkpoint " + temporary.string());
    }
    std::filesystem::rename(temporary, file);
  }

  DsemCheckpoint::Content DsemCheckpoint::read(const std::filesystem::path &file, const std::string &expected)
  {
    const std::string path = file.string();
    if (!std::filesystem::is_regular_file(file))
      throw InputError("--restart", path, "an existing checkpoint file (checkpoint.h5 of a run folder)");
    // A corrupt file is reported by us, not by HDF5's error stack on stderr.
    H5E_auto2_t old_handler;
    void *old_data;
    H5Eget_auto2(H5E_DEFAULT, &old_handler, &old_data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    struct Restore
    {
      H5E_auto2_t handler;
      void *data;
      ~Restore() { H5Eset_auto2(H5E_DEFAULT, handler, data); }
    } restore{old_handler, old_data};

    File f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    if (f.id() < 0)
      throw InputError("--restart", path, "a readable HDF5 checkpoint (the file is corrupt or not HDF5)");
    if (read_string(f.id(), "format") != format_name)
      throw InputError("--restart", path, "a DSEM checkpoint written by dsemfem (format attribute missing or different)");
    Content c;
    c.fingerprint = read_string(f.id(), "fingerprint");
    if (c.fingerprint != expected)
      throw InputError("--restart", path,
                       "a checkpoint of this scene; it was written for a different one:\n  checkpoint: " + c.fingerprint +
                         "\n  scene:      " + expected);
    const std::vector<double> scalars = read_doubles(f.id(), "scalars", path);
    const std::vector<double> energies = read_doubles(f.id(), "energies", path);
    if (scalars.size() != 11 || energies.size() != 8)
      throw InputError("--restart", path, "a consistent dsemfem checkpoint (scalar records have the wrong size)");
    ExplicitIntegrator::Snapshot &s = c.snapshot;
    s.time = scalars[0], s.load_time = scalars[1], s.time_step = scalars[2], s.frozen = scalars[3] != 0;
    s.n_steps = static_cast<std::size_t>(scalars[4]);
    s.kinetic_free = scalars[5], s.last_dissipation = scalars[6], s.fracture_energy = scalars[7];
    s.max_overlap = scalars[8], s.n_broken = static_cast<std::size_t>(scalars[9]);
    s.state.plastic_work = scalars[10];
    EnergyBalance &e = s.energies;
    e.kinetic = energies[0], e.kinetic_staggered = energies[1], e.strain = energies[2], e.external_work = energies[3];
    e.dissipated = energies[4], e.initial = energies[5], e.energy_in = energies[6], e.peak_strain = energies[7];
    s.u = read_field(f.id(), "u", path);
    s.v = read_field(f.id(), "v", path);
    s.f_int = read_field(f.id(), "f_int", path);
    if (has(f.id(), "f_int_old_x"))
      s.f_int_old = read_field(f.id(), "f_int_old", path);
    s.reaction = read_doubles(f.id(), "reaction", path);
    s.v_constrained_old = read_doubles(f.id(), "v_constrained_old", path);
    if (has(f.id(), "plastic_strain"))
      {
        s.state.plastic_strain = read_doubles(f.id(), "plastic_strain", path);
        s.state.equivalent_plastic_strain = read_doubles(f.id(), "equivalent_plastic_strain", path);
      }
    if (has(f.id(), "bond_plastic_elongation"))
      s.state.bond_plastic_elongation = read_doubles(f.id(), "bond_plastic_elongation", path);
    {
      const hid_t set = H5Dopen2(f.id(), "bond_states", H5P_DEFAULT);
      if (set < 0)
        throw InputError("--restart", path, "a complete dsemfem checkpoint (dataset 'bond_states' is missing)");
      const hid_t space = H5Dget_space(set);
      hsize_t n = 0;
      H5Sget_simple_extent_dims(space, &n, nullptr);
      c.bond_states.resize(n);
      const herr_t status = H5Dread(set, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, c.bond_states.data());
      H5Sclose(space);
      H5Dclose(set);
      if (status < 0)
        throw InputError("--restart", path, "a readable dsemfem checkpoint (dataset 'bond_states' is corrupt)");
    }
    return c;
  }
} // namespace dsem
