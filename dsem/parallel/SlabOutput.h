// What rank 0 writes for a run decomposed into slabs (DistributedExplicitSolver): history.csv rows
// of values already summed over the ranks, and fields.xdmf/h5 with every rank's owned spheres
// gathered to rank 0 in the whole lattice's order (the same files as one rank's DsemOutput).
// Constructor and write_fields are collective over MPI_COMM_WORLD; write_history is called by
// every rank with the same row and writes on rank 0 only.
#pragma once

#include "dsem/base/VectorField.h"
#include "dsem/io/CsvWriter.h"
#include "dsem/io/RunFolder.h"
#include "dsem/io/XdmfPointWriter.h"
#include "dsem/parallel/SlabDecomposition.h"

#include <memory>
#include <string>
#include <vector>

namespace dsem
{
  class SlabOutput
  {
  public:
    // owned: local indices of this rank's owned spheres; sphere_class, mass, volume: per local
    // sphere (the static fields). spacing, first_centre: the whole lattice.
    SlabOutput(RunFolder &folder, const SlabDecomposition &decomposition, const std::vector<std::size_t> &owned,
               double spacing, const CubicLattice::Point &first_centre, const std::vector<std::string> &history_columns,
               bool write_fields, const std::vector<double> &sphere_class, const std::vector<double> &mass,
               const std::vector<double> &volume);

    void write_history(const std::vector<double> &row);
    // Per local sphere: u, v, f and the stress (9 values, row-major).
    void write_fields(double time, const VectorField &u, const VectorField &v, const VectorField &f,
                      const std::vector<double> &stress);

  private:
    // Owned values (`width` per sphere, in local order) of all ranks, in global sphere order on
    // rank 0 (empty elsewhere).
    std::vector<double> gather(const std::vector<double> &values, int width) const;
    std::vector<double> owned_values(const std::vector<double> &per_sphere, int width) const;
    std::vector<double> owned_values(const VectorField &field) const;

    const SlabDecomposition &decomposition_;
    const std::vector<std::size_t> &owned_;
    double spacing_;
    CubicLattice::Point first_centre_;
    bool writer_, write_fields_;
    std::unique_ptr<CsvWriter> history_;
    std::unique_ptr<XdmfPointWriter> fields_;
  };
} // namespace dsem
