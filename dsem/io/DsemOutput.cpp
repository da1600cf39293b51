#include "dsem/io/DsemOutput.h"

namespace dsem
{
  DsemOutput::DsemOutput(RunFolder &folder, const DsemSystem &system) : system_(system)
  {
    const OutputSettings &out = system.model().output;
    for (const NamedRegion &p : out.probes)
      probes_.push_back({p.name, system.select(p.region, "Output/probes")});
    for (const NamedRegion &r : out.reactions)
      reactions_.push_back({r.name, system.select(r.region, "Output/reactions")});

    std::vector<std::string> columns{"step", "time", "kinetic", "strain", "external_work", "dissipated", "balance_error"};
    for (const auto &p : probes_)
      for (const char *c : {"ux", "uy", "uz"})
        columns.push_back(p.name + "_" + c);
    for (const auto &r : reactions_)
      for (const char *c : {"fx", "fy", "fz"})
        columns.push_back(r.name + "_" + c);
    history_ = std::make_unique<CsvWriter>(folder.path("history.csv"), columns);

    if (out.write_fields)
      {
        fields_ = std::make_unique<XdmfPointWriter>(folder.directory(), "fields");
        const CubicLattice &lattice = system.lattice();
        std::vector<std::int32_t> sphere_class(lattice.n_spheres());
        for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
          sphere_class[s] = static_cast<std::int32_t>(lattice.sphere_class(s));
        fields_->add_static_field("class", sphere_class);
        fields_->add_static_field("mass", FieldKind::scalar, system.mass());
        fields_->add_static_field("volume", FieldKind::scalar, system.volume());
      }
  }

  void DsemOutput::write_fields(double time, const VectorField &u, const VectorField &v, const VectorField &force)
  {
    if (!fields_)
      return;
    const CubicLattice &lattice = system_.lattice();
    const std::size_t n = lattice.n_spheres();
    std::vector<double> x(3 * n);
    for (std::size_t s = 0; s < n; ++s)
      {
        const auto X = lattice.reference_position(s);
        x[3 * s] = X[0] + u.x[s], x[3 * s + 1] = X[1] + u.y[s], x[3 * s + 2] = X[2] + u.z[s];
      }
    std::vector<double> stress;
    system_.internal_force().sphere_stress(u, system_.volume(), stress);
    fields_->begin_step(time, x.data(), n);
    fields_->add_field("displacement", FieldKind::vector, u.interleaved().data());
    fields_->add_field("velocity", FieldKind::vector, v.interleaved().data());
    fields_->add_field("force", FieldKind::vector, force.interleaved().data());
    fields_->add_field("stress", FieldKind::tensor, stress.data());
    fields_->end_step();
  }

  std::array<double, 3> DsemOutput::mean_displacement(const NamedSet &set, const VectorField &u) const
  {
    std::array<double, 3> m{{0, 0, 0}};
    for (std::size_t s : set.spheres)
      m[0] += u.x[s], m[1] += u.y[s], m[2] += u.z[s];
    for (double &v : m)
      v /= set.spheres.size();
    return m;
  }

  void DsemOutput::write_history(std::size_t step, double time, const EnergyBalance &e, const VectorField &u,
                                 const std::vector<std::array<double, 3>> &reactions)
  {
    std::vector<double> row{double(step), time, e.kinetic, e.strain, e.external_work, e.dissipated,
                            e.relative_balance_error()};
    for (const auto &p : probes_)
      for (double v : mean_displacement(p, u))
        row.push_back(v);
    for (const auto &r : reactions)
      for (double v : r)
        row.push_back(v);
    history_->add_row(row);
  }
} // namespace dsem
