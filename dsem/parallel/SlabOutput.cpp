#include "dsem/parallel/SlabOutput.h"

// The C interface only (dsem links MPI::MPI_C, not the deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>

namespace dsem
{
  SlabOutput::SlabOutput(RunFolder &folder, const SlabDecomposition &decomposition,
                         const std::vector<std::size_t> &owned, double spacing, const CubicLattice::Point &first_centre,
                         const std::vector<std::string> &history_columns, bool write_fields,
                         const std::vector<double> &sphere_class, const std::vector<double> &mass,
                         const std::vector<double> &volume)
    : decomposition_(decomposition), owned_(owned), spacing_(spacing), first_centre_(first_centre)
    , writer_(decomposition.rank() == 0), write_fields_(write_fields)
  {
    if (writer_)
      history_ = std::make_unique<CsvWriter>(folder.path("history.csv"), history_columns);
    if (!write_fields_)
      return;
    const std::vector<double> c = gather(owned_values(sphere_class, 1), 1), m = gather(owned_values(mass, 1), 1),
                              v = gather(owned_values(volume, 1), 1);
    if (!writer_)
      return;
    fields_ = std::make_unique<XdmfPointWriter>(folder.directory(), "fields");
    std::vector<std::int32_t> classes(c.size());
    for (std::size_t i = 0; i < c.size(); ++i)
      classes[i] = static_cast<std::int32_t>(c[i]);
    fields_->add_static_field("class", classes);
    fields_->add_static_field("mass", FieldKind::scalar, m);
    fields_->add_static_field("volume", FieldKind::scalar, v);
  }

  void SlabOutput::write_history(const std::vector<double> &row)
  {
    if (history_)
      history_->add_row(row);
  }

  std::vector<double> SlabOutput::owned_values(const std::vector<double> &per_sphere, int width) const
  {
    std::vector<double> out(width * owned_.size());
    for (std::size_t i = 0; i < owned_.size(); ++i)
      std::copy_n(per_sphere.begin() + width * owned_[i], width, out.begin() + width * i);
    return out;
  }

  std::vector<double> SlabOutput::owned_values(const VectorField &field) const
  {
    std::vector<double> out(3 * owned_.size());
    for (std::size_t i = 0; i < owned_.size(); ++i)
      for (int d = 0; d < 3; ++d)
        out[3 * i + d] = field.component(d)[owned_[i]];
    return out;
  }

  void SlabOutput::write_fields(double time, const VectorField &u, const VectorField &v, const VectorField &f,
                                const std::vector<double> &stress)
  {
    if (!write_fields_)
      return;
    const std::vector<double> gu = gather(owned_values(u), 3), gv = gather(owned_values(v), 3),
                              gf = gather(owned_values(f), 3), gs = gather(owned_values(stress, 9), 9);
    if (!writer_)
      return;
    const std::size_t n = gu.size() / 3;
    const auto &N = decomposition_.n_global();
    std::vector<double> x(3 * n);
    for (std::size_t s = 0; s < n; ++s)
      {
        // Reference position as CubicLattice computes it for the whole lattice.
        const std::size_t g[3] = {s % N[0], (s / N[0]) % N[1], s / (static_cast<std::size_t>(N[0]) * N[1])};
        for (int d = 0; d < 3; ++d)
          x[3 * s + d] = first_centre_[d] + g[d] * spacing_ + gu[3 * s + d];
      }
    fields_->begin_step(time, x.data(), n);
    fields_->add_field("displacement", FieldKind::vector, gu.data());
    fields_->add_field("velocity", FieldKind::vector, gv.data());
    fields_->add_field("force", FieldKind::vector, gf.data());
    fields_->add_field("stress", FieldKind::tensor, gs.data());
    fields_->end_step();
  }

  std::vector<double> SlabOutput::gather(const std::vector<double> &values, int width) const
  {
    const SlabDecomposition &dec = decomposition_;
    const int n_ranks = static_cast<int>(dec.n_ranks());
    std::vector<int> counts(n_ranks), offsets(n_ranks);
    for (int r = 0; r < n_ranks; ++r)
      {
        counts[r] = static_cast<int>(width * dec.n_owned_spheres(r));
        offsets[r] = r == 0 ? 0 : offsets[r - 1] + counts[r - 1];
      }
    std::vector<double> received(writer_ ? offsets.back() + counts.back() : 0);
    MPI_Gatherv(values.data(), static_cast<int>(values.size()), MPI_DOUBLE, received.data(), counts.data(),
                offsets.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (!writer_)
      return {};
    std::vector<double> global(received.size());
    for (int r = 0; r < n_ranks; ++r)
      {
        const std::vector<std::size_t> index = dec.owned_global_indices(r);
        for (std::size_t i = 0; i < index.size(); ++i)
          std::copy_n(received.begin() + offsets[r] + width * i, width, global.begin() + width * index[i]);
      }
    return global;
  }
} // namespace dsem
