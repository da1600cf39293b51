// What a DSEM run writes into its run folder: field snapshots of the spheres (fields.xdmf +
// fields.h5: displacement, velocity, force, Love-Weber stress, damage, plastic strain; class,
// mass, volume as static fields) and history.csv (energies, plastic work, broken bonds, contact
// overlap, probe displacements, support reactions). Empty lattice sites (voids) are not written;
// then a static field "site" gives each point's lattice index.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/integrators/EnergyBalance.h"
#include "dsem/io/CsvWriter.h"
#include "dsem/io/RunFolder.h"
#include "dsem/io/XdmfPointWriter.h"
#include "dsem/system/DsemSystem.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace dsem
{
  class DsemOutput
  {
  public:
    struct NamedSet
    {
      std::string name;
      std::vector<std::size_t> spheres;
    };

    DsemOutput(RunFolder &folder, const DsemSystem &system);

    const std::vector<NamedSet> &probes() const { return probes_; }
    const std::vector<NamedSet> &reactions() const { return reactions_; }

    // state: plastic state of the lattice (may be empty for elastic runs).
    void write_fields(double time, const VectorField &u, const VectorField &v, const VectorField &force,
                      const LatticeState &state);
    struct Extra
    {
      double plastic_work = 0;
      std::size_t broken_bonds = 0;
      double max_overlap = 0;    // largest overlap 2r - d of the current contacts [m]
      std::size_t n_contacts = 0; // contact pairs in the current configuration
    };
    // reactions: one total per reaction set, in the order of reactions().
    void write_history(std::size_t step, double time, const EnergyBalance &energies, const VectorField &u,
                       const std::vector<std::array<double, 3>> &reactions, const Extra &extra);

    std::array<double, 3> mean_displacement(const NamedSet &set, const VectorField &u) const;
    std::size_t n_field_outputs() const { return fields_ ? fields_->n_steps() : 0; }

  private:
    // values (components per sphere) of the written spheres only: values itself when every site
    // holds a sphere, else gathered into buffer.
    const double *written(const double *values, unsigned int components, std::vector<double> &buffer) const;

    const DsemSystem &system_;
    std::vector<std::size_t> written_spheres_; // empty: all
    std::unique_ptr<XdmfPointWriter> fields_;
    std::unique_ptr<CsvWriter> history_;
    std::vector<NamedSet> probes_, reactions_;
  };
} // namespace dsem
