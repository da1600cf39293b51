#include "dsem/io/DsemOutput.h"

#include <algorithm>
#include <cmath>

namespace dsem
{
  DsemOutput::DsemOutput(RunFolder &folder, const DsemSystem &system) : system_(system)
  {
    const OutputSettings &out = system.model().output;
    for (const NamedRegion &p : out.probes)
      probes_.push_back({p.name, system.select(p.region, "Output/probes")});
    for (const NamedRegion &r : out.reactions)
      reactions_.push_back({r.name, system.select(r.region, "Output/reactions")});

    std::vector<std::string> columns{"step",       "time",         "kinetic",      "strain",     "external_work",
                                     "dissipated", "balance_error", "plastic_work", "broken_bonds", "max_contact_overlap",
                                     "contacts"};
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
        std::vector<std::int32_t> sphere_class, site;
        for (std::size_t s = 0; s < lattice.n_spheres(); ++s)
          if (!lattice.is_empty_site(s))
            {
              sphere_class.push_back(static_cast<std::int32_t>(lattice.sphere_class(s)));
              site.push_back(static_cast<std::int32_t>(s));
              if (lattice.has_empty_sites())
                written_spheres_.push_back(s);
            }
        fields_->add_static_field("class", sphere_class);
        if (lattice.has_empty_sites())
          fields_->add_static_field("site", site);
        std::vector<double> buffer;
        const double *mass = written(system.mass().data(), 1, buffer);
        fields_->add_static_field("mass", FieldKind::scalar, std::vector<double>(mass, mass + sphere_class.size()));
        const double *volume = written(system.volume().data(), 1, buffer);
        fields_->add_static_field("volume", FieldKind::scalar, std::vector<double>(volume, volume + sphere_class.size()));
      }
  }

  const double *DsemOutput::written(const double *values, unsigned int components, std::vector<double> &buffer) const
  {
    if (written_spheres_.empty())
      return values;
    buffer.resize(components * written_spheres_.size());
    for (std::size_t i = 0; i < written_spheres_.size(); ++i)
      for (unsigned int c = 0; c < components; ++c)
        buffer[components * i + c] = values[components * written_spheres_[i] + c];
    return buffer.data();
  }

  void DsemOutput::write_fields(double time, const VectorField &u, const VectorField &v, const VectorField &force,
                                const LatticeState &state)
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
    LatticeState scratch = state;
    const InternalForce::Context context = system_.context(state, scratch, nullptr);
    system_.internal_force().sphere_stress(u, system_.volume(), stress, &context);
    std::vector<double> buffer;
    fields_->begin_step(time, written(x.data(), 3, buffer), written_spheres_.empty() ? n : written_spheres_.size());
    fields_->add_field("displacement", FieldKind::vector, written(u.interleaved().data(), 3, buffer));
    fields_->add_field("velocity", FieldKind::vector, written(v.interleaved().data(), 3, buffer));
    fields_->add_field("force", FieldKind::vector, written(force.interleaved().data(), 3, buffer));
    fields_->add_field("stress", FieldKind::tensor, written(stress.data(), 9, buffer));
    if (system_.settings().fracture())
      fields_->add_field("damage", FieldKind::scalar, written(system_.damage().data(), 1, buffer));
    if (!state.equivalent_plastic_strain.empty())
      {
        fields_->add_field("equivalent_plastic_strain", FieldKind::scalar,
                           written(state.equivalent_plastic_strain.data(), 1, buffer));
        std::vector<double> tensor(9 * n);
        const int index[9] = {0, 5, 4, 5, 1, 3, 4, 3, 2};
        for (std::size_t s = 0; s < n; ++s)
          for (int c = 0; c < 9; ++c)
            tensor[9 * s + c] = state.plastic_strain[6 * s + index[c]];
        fields_->add_field("plastic_strain", FieldKind::tensor, written(tensor.data(), 9, buffer));
      }
    if (!state.bond_plastic_elongation.empty())
      {
        // Largest plastic strain |p| / l of the bonds at each sphere.
        std::vector<double> plastic(n, 0.0);
        const double L = lattice.spacing();
        for (std::size_t s = 0; s < n; ++s)
          for (int d = 0; d < CubicLattice::n_directions; ++d)
            if (lattice.has_bond(s, d))
              {
                const double length = CubicLattice::is_diagonal(d) ? std::sqrt(2.0) * L : L;
                const double e = std::abs(state.bond_plastic_elongation[CubicLattice::n_directions * s + d]) / length;
                const std::size_t j = s + lattice.offset(d);
                plastic[s] = std::max(plastic[s], e);
                plastic[j] = std::max(plastic[j], e);
              }
        fields_->add_field("bond_plastic_strain", FieldKind::scalar, written(plastic.data(), 1, buffer));
      }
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
                                 const std::vector<std::array<double, 3>> &reactions, const Extra &extra)
  {
    std::vector<double> row{double(step),
                            time,
                            e.kinetic,
                            e.strain,
                            e.external_work,
                            e.dissipated,
                            e.relative_balance_error(),
                            extra.plastic_work,
                            double(extra.broken_bonds),
                            extra.max_overlap,
                            double(extra.n_contacts)};
    for (const auto &p : probes_)
      for (double v : mean_displacement(p, u))
        row.push_back(v);
    for (const auto &r : reactions)
      for (double v : r)
        row.push_back(v);
    history_->add_row(row);
  }
} // namespace dsem
