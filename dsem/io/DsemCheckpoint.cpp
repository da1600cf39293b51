#include "dsem/io/DsemCheckpoint.h"

#include "dsem/io/CheckpointFile.h"

namespace dsem
{
  namespace
  {
    constexpr const char *format_name = "dsemfem DSEM checkpoint 1";

    void write_field(CheckpointFile &file, const std::string &name, const VectorField &f)
    {
      file.write(name + "_x", f.x);
      file.write(name + "_y", f.y);
      file.write(name + "_z", f.z);
    }

    VectorField read_field(const CheckpointFile &file, const std::string &name)
    {
      VectorField f;
      f.x = file.read_doubles(name + "_x");
      f.y = file.read_doubles(name + "_y", f.x.size());
      f.z = file.read_doubles(name + "_z", f.x.size());
      return f;
    }
  } // namespace

  void DsemCheckpoint::write(const std::filesystem::path &file, const Content &c)
  {
    CheckpointFile f = CheckpointFile::create(file, format_name, c.fingerprint);
    const ExplicitIntegrator::Snapshot &s = c.snapshot;
    const EnergyBalance &e = s.energies;
    f.write("scalars", std::vector<double>{s.time, s.load_time, s.time_step, s.frozen ? 1.0 : 0.0, double(s.n_steps),
                                           s.kinetic_free, s.last_dissipation, s.fracture_energy, s.max_overlap,
                                           double(s.n_broken), s.state.plastic_work});
    f.write("energies", std::vector<double>{e.kinetic, e.kinetic_staggered, e.strain, e.external_work, e.dissipated,
                                            e.initial, e.energy_in, e.peak_strain});
    write_field(f, "u", s.u);
    write_field(f, "v", s.v);
    write_field(f, "f_int", s.f_int);
    if (s.f_int_old.size() > 0)
      write_field(f, "f_int_old", s.f_int_old);
    f.write("reaction", s.reaction);
    f.write("v_constrained_old", s.v_constrained_old);
    f.write("bond_states", c.bond_states);
    if (!s.state.plastic_strain.empty())
      {
        f.write("plastic_strain", s.state.plastic_strain);
        f.write("equivalent_plastic_strain", s.state.equivalent_plastic_strain);
      }
    if (!s.state.bond_plastic_elongation.empty())
      f.write("bond_plastic_elongation", s.state.bond_plastic_elongation);
    f.commit();
  }

  DsemCheckpoint::Content DsemCheckpoint::read(const std::filesystem::path &file, const std::string &expected)
  {
    const CheckpointFile f = CheckpointFile::open(file, format_name, expected);
    Content c;
    c.fingerprint = expected;
    const std::vector<double> scalars = f.read_doubles("scalars", 11);
    const std::vector<double> energies = f.read_doubles("energies", 8);
    ExplicitIntegrator::Snapshot &s = c.snapshot;
    s.time = scalars[0], s.load_time = scalars[1], s.time_step = scalars[2], s.frozen = scalars[3] != 0;
    s.n_steps = static_cast<std::size_t>(scalars[4]);
    s.kinetic_free = scalars[5], s.last_dissipation = scalars[6], s.fracture_energy = scalars[7];
    s.max_overlap = scalars[8], s.n_broken = static_cast<std::size_t>(scalars[9]);
    s.state.plastic_work = scalars[10];
    EnergyBalance &e = s.energies;
    e.kinetic = energies[0], e.kinetic_staggered = energies[1], e.strain = energies[2], e.external_work = energies[3];
    e.dissipated = energies[4], e.initial = energies[5], e.energy_in = energies[6], e.peak_strain = energies[7];
    s.u = read_field(f, "u");
    s.v = read_field(f, "v");
    s.f_int = read_field(f, "f_int");
    if (f.has("f_int_old_x"))
      s.f_int_old = read_field(f, "f_int_old");
    s.reaction = f.read_doubles("reaction");
    s.v_constrained_old = f.read_doubles("v_constrained_old");
    if (f.has("plastic_strain"))
      {
        s.state.plastic_strain = f.read_doubles("plastic_strain");
        s.state.equivalent_plastic_strain = f.read_doubles("equivalent_plastic_strain");
      }
    if (f.has("bond_plastic_elongation"))
      s.state.bond_plastic_elongation = f.read_doubles("bond_plastic_elongation");
    c.bond_states = f.read_bytes("bond_states");
    return c;
  }
} // namespace dsem
